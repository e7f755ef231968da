#include "seqmatchnet/provenance/run_provenance.h"

#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/run_folder.h"
#include "seqmatchnet/data/io/hdf5_file.h"
#include "seqmatchnet/data/release/release_presets.h"
#include "seqmatchnet/provenance/build_info.h"
#include "seqmatchnet/provenance/file_hasher.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/provenance/options_json.h"
#include "seqmatchnet/provenance/runtime_info.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace {

// The file a matrix spec names: "run.h5:/group/desc" -> "run.h5".
std::string spec_file(const std::string& spec) {
  const std::optional<Hdf5Spec> h5 = parse_hdf5_spec(spec);
  return h5 ? h5->file : spec;
}

void add_traversal_files(const TraversalFilesOptions& t, const std::string& prefix, std::vector<InputFile>& out) {
  if (!t.descriptors.empty()) out.push_back({prefix + ".descriptors", spec_file(t.descriptors)});
  if (!t.pixels.empty()) out.push_back({prefix + ".pixels", t.pixels});
  out.push_back({prefix + ".positions", spec_file(t.positions)});
  if (!t.seq_bounds.empty()) out.push_back({prefix + ".seq_bounds", spec_file(t.seq_bounds)});
}

void add_release_files(const ReleaseOptions& r, std::vector<InputFile>& out) {
  const ReleasePreset& preset = find_release_preset(r.dataset);
  const std::string prefix = "data.seqnet_release.";
  for (const bool query : {false, true}) {
    const ReleaseTraversalPaths p = release_traversal_paths(r.root, preset, r.descriptors, query);
    const std::string traversal = prefix + (query ? "query" : "reference");
    out.push_back({traversal + ".descriptors", p.descriptors});
    out.push_back({traversal + ".names", p.names});
    if (!p.seq_bounds.empty()) out.push_back({traversal + ".seq_bounds", p.seq_bounds});
  }
  const std::filesystem::path structs = std::filesystem::path(r.root) / "structFiles";
  out.push_back({prefix + "train_struct", (structs / preset.train_struct).string()});
  out.push_back({prefix + "val_struct", (structs / preset.val_struct).string()});
  out.push_back({prefix + "test_struct", (structs / preset.test_struct).string()});
}

// The same file under several roles (Nordland's one names file, Oxford's val = test struct)
// is hashed and listed once, under its first role.
std::vector<InputFile> distinct_files(const std::vector<InputFile>& files) {
  std::vector<InputFile> out;
  std::set<std::string> seen;
  for (const InputFile& f : files) {
    if (f.path.empty()) continue;
    if (seen.insert(std::filesystem::absolute(f.path).lexically_normal().string()).second) out.push_back(f);
  }
  return out;
}

nlohmann::json software_json() {
  const BuildInfo& b = build_info();
  const RuntimeInfo r = runtime_info();
  return {{"seqmatchnet", {{"version", b.version}, {"git_commit", b.git_commit}, {"git_tree", b.git_tree}}},
          {"libtorch", r.libtorch},
          {"blas", r.blas},
          {"blas_library", r.blas_library},
          {"blas_threads", r.blas_threads},
          {"compiler", b.compiler},
          {"build_type", b.build_type}};
}

nlohmann::json machine_json(const std::string& device) {
  const HostInfo h = host_info();
  return {{"hostname", h.hostname},
          {"os", h.os},
          {"cpu", h.cpu},
          {"cores", h.cores},
          {"memory_bytes", h.memory_bytes},
          {"working_directory", h.working_directory},
          {"threads", runtime_info().torch_threads},
          {"device", device},
          {"cpu_bf16", cpu_bf16_features().flags()}};  // what precision: auto finds (runtime/precision.h)
}

}  // namespace

std::vector<InputFile> data_input_files(const DataOptions& data) {
  std::vector<InputFile> files;
  if (data.source == DataSource::kFiles) {
    add_traversal_files(data.reference, "data.reference", files);
    add_traversal_files(data.query, "data.query", files);
  } else if (data.source == DataSource::kSeqnetRelease) {
    add_release_files(data.seqnet_release, files);
  }
  return distinct_files(files);
}

nlohmann::json data_description(const DataOptions& data) {
  nlohmann::json j = {{"source", choice_name(data.source)}};
  if (data.source == DataSource::kSynthetic) j["synthetic"] = JsonWriter::write(data.synthetic);
  if (data.source == DataSource::kFiles) {
    j["files"] = {{"reference", JsonWriter::write(data.reference)}, {"query", JsonWriter::write(data.query)}};
    // Descriptors of images: how they were computed (their cached file, named by the key of the
    // images and these options, is among the hashed inputs).
    if (!data.reference.images.empty() || !data.query.images.empty()) j["describe"] = JsonWriter::write(data.describe);
  }
  if (data.source == DataSource::kSeqnetRelease) j["seqnet_release"] = JsonWriter::write(data.seqnet_release);
  j["splits"] = JsonWriter::write(data.splits);
  j["radius"] = JsonWriter::write(data.radius);
  return j;
}

nlohmann::json record_provenance(const std::string& dir, const ProvenanceRequest& request) {
  nlohmann::json p;
  p["command_line"] = command_line();
  p["started_at"] = now_utc();
  p["software"] = software_json();
  p["machine"] = machine_json(request.device);
  if (!request.job.is_null()) p["job"] = request.job;
  if (request.data) p["data"] = data_description(*request.data);

  std::vector<InputFile> files = request.inputs;
  if (request.data) {
    const std::vector<InputFile> data_files = data_input_files(*request.data);
    files.insert(files.end(), data_files.begin(), data_files.end());
  }
  FileHasher hasher(request.hash_cache.empty() ? (std::filesystem::path(dir) / ".hash-cache.json").string()
                                               : request.hash_cache);
  p["inputs"] = nlohmann::json::array();
  for (const InputFile& f : distinct_files(files)) {
    const HashedFile h = hasher.hash(f.path);
    p["inputs"].push_back(
        {{"role", f.role}, {"path", h.path}, {"bytes", h.bytes}, {"modified", h.modified}, {"sha256", h.sha256}});
  }
  hasher.save();
  hasher.log_summary();
  const HashingStats& s = hasher.stats();
  p["hashing"] = {{"files", s.files}, {"hashed", s.hashed}, {"bytes_hashed", s.bytes_hashed}, {"seconds", s.seconds}};
  write_text_file((std::filesystem::path(dir) / "provenance.json").string(), p.dump(2) + "\n");
  return p;
}

nlohmann::json record_run_provenance(RunFolder& run, const ProvenanceRequest& request) {
  nlohmann::json p = record_provenance(run.dir(), request);
  run.attach_provenance(p);
  return p;
}

std::string training_provenance_json(const nlohmann::json& run_provenance, const std::string& config_yaml) {
  nlohmann::json t = run_provenance;
  t["config_yaml"] = config_yaml;
  return t.dump();
}

std::map<std::string, std::string> data_hashes(const nlohmann::json& provenance) {
  std::map<std::string, std::string> out;
  if (!provenance.is_object() || !provenance.contains("inputs")) return out;
  for (const auto& f : provenance["inputs"]) {
    if (f.value("role", "").rfind("data.", 0) == 0) out[f.value("path", "")] = f.value("sha256", "");
  }
  return out;
}

std::string trained_on_line(const std::string& training_provenance) {
  if (training_provenance.empty()) return "unknown (the checkpoint records no training provenance)";
  const nlohmann::json p = nlohmann::json::parse(training_provenance, nullptr, /*allow_exceptions=*/false);
  if (!p.is_object() || !p.contains("data")) return "unknown (no data recorded)";
  const nlohmann::json& d = p["data"];
  const std::string source = d.value("source", "unknown");
  if (source == "synthetic") {
    const nlohmann::json& s = d["synthetic"];
    return fmt::format("synthetic route (simulator seed {}, {} reference frames, {}-D)", s.value("seed", int64_t{0}),
                       s.value("reference_frames", int64_t{0}), s.value("dim", int64_t{0}));
  }
  std::vector<std::string> parts;
  for (const auto& f : p.value("inputs", nlohmann::json::array())) {
    const std::string role = f.value("role", "");
    // The frames themselves: descriptor files, or the pixels that descriptors (and image models) come from.
    const bool frames = role.find("descriptors") != std::string::npos || role.find("pixels") != std::string::npos;
    if (role.rfind("data.", 0) != 0 || !frames) continue;
    parts.push_back(fmt::format("{} (sha256 {})", std::filesystem::path(f.value("path", "")).filename().string(),
                                f.value("sha256", "").substr(0, 12)));
  }
  std::string what = source == "seqnet-release"
                         ? fmt::format("seqnet-release {}", d["seqnet_release"].value("dataset", "?"))
                         : std::string("files");
  return what + (parts.empty() ? "" : ": " + fmt::format("{}", fmt::join(parts, ", ")));
}

}  // namespace seqmatchnet
