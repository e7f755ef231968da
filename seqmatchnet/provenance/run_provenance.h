#pragma once
// Where a result came from: every run folder (train, eval, figures, reproduce) gets a
// provenance.json, and its metrics.json the same object under "provenance":
//
//   command_line       ["seqmatchnet", "train", "configs/demo.yaml", ...] as typed
//   started_at         ISO 8601 UTC
//   software           seqmatchnet {version, git_commit, git_tree}, libtorch, blas, blas_library,
//                      blas_threads, compiler, build_type
//   machine            hostname, os, cpu, cores, memory_bytes, working_directory, threads (used),
//                      device
//   data               source; synthetic: the simulator options (no files); files: the file specs;
//                      seqnet-release: root, dataset preset, descriptors subfolder; splits, radii
//   inputs             [{role, path, bytes, modified, sha256}] every file the run reads: the data
//                      (roles "data.reference.descriptors", "data.seqnet_release.train_struct",
//                      ...), the config, a checkpoint, a suite
//   hashing            {files, hashed, bytes_hashed, seconds}: what computing the digests cost
//
// Digests are cached in the folder's .hash-cache.json (provenance/file_hasher.h).

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/data/dataset.h"

namespace seqmatchnet {

class RunFolder;

// A file a run reads, and what for.
struct InputFile {
  std::string role;  // "config", "checkpoint", "data.query.descriptors", ...
  std::string path;
};

// The files that hold `data`'s traversals, splits and radii: none for synthetic; for files the
// descriptors (the file part of "file.h5:/dataset"), positions and seq_bounds of each traversal;
// for seqnet-release the preset's descriptor, names and sequence-bound files and its struct files.
std::vector<InputFile> data_input_files(const DataOptions& data);

// `data` without its files: the source and what selects the data there (the simulator options
// for synthetic, the preset for seqnet-release), the splits and radii.
nlohmann::json data_description(const DataOptions& data);

struct ProvenanceRequest {
  const DataOptions* data = nullptr;  // the data the run reads (resolved), or none
  std::vector<InputFile> inputs;      // files beyond the data: config, checkpoint, suite
  std::string device = "cpu";
  std::string hash_cache;             // the hash cache file; "" = <dir>/.hash-cache.json
  // The job the run belongs to, e.g. {"workers": 2, "workers_per_machine": 2} for data-parallel
  // training (machine.threads is then each worker's); null = not recorded.
  nlohmann::json job;
};

// Collects the provenance (hashing every input, through the cache), logs what hashing cost,
// writes <dir>/provenance.json atomically and returns the object.
nlohmann::json record_provenance(const std::string& dir, const ProvenanceRequest& request);

// The same for a run folder, whose metrics.json then carries it under "provenance".
nlohmann::json record_run_provenance(RunFolder& run, const ProvenanceRequest& request);

// What a checkpoint keeps of its training run: the run's provenance plus the resolved config
// as YAML text ("config_yaml"). Its data inputs are what `eval` reports as "trained on".
std::string training_provenance_json(const nlohmann::json& run_provenance, const std::string& config_yaml);

// The data inputs of a provenance object (roles "data.*"), as {path: sha256}.
std::map<std::string, std::string> data_hashes(const nlohmann::json& provenance);

// One line saying which data trained a model, from its training provenance (JSON text):
// "synthetic route (seed 7, 200 reference frames)", "files ref.npy (sha256 1a2b3c4d), ..." (the
// descriptor or pixel files),
// "seqnet-release nordland-sw (netvlad-pytorch): 4 files"; "unknown (checkpoint without
// provenance)" when the text is empty.
std::string trained_on_line(const std::string& training_provenance);

}  // namespace seqmatchnet
