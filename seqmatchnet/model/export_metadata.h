#pragma once
// What every TorchScript export carries besides its forward code (export.h lists the
// attributes): shared by the transform's export (export.cc) and the sequence-descriptor
// models' (export_sequence.cc). Internal to model/.

#include <cstdint>
#include <map>
#include <string>

#include <torch/script.h>

#include "seqmatchnet/model/export.h"

namespace seqmatchnet {

// TorchScript source of tensor_checksum(name, t) and verify(); the module defines its own
// compute_checksum() -> str over its parameters and shape.
extern const char* const kChecksumSource;

// TorchScript source of window_starts(n) and sequence_distances(r, q): the Eq. 4 matrix of two
// traversals' descriptors at L = self.seq_len, windows shifted inward at the ends.
extern const char* const kSequenceDistanceSource;

// Registers kind, seq_len, in_dim, out_dim, an empty checksum, parameter_sha256 of
// `parameters` (name -> tensor, as the module's state_dict names them), the seqmatchnet
// version and commit and the provenance attributes with their metadata_sha256.
void register_export_metadata(torch::jit::Module& module, const std::string& kind, int64_t seq_len, int64_t in_dim,
                              int64_t out_dim, const std::map<std::string, torch::Tensor>& parameters,
                              const ExportProvenance& provenance);

// Defines `source` (the module's forward code and its compute_checksum() -> str) with the
// checksum methods, computes `checksum` with them, and writes the module to `path` atomically.
void finish_export(torch::jit::Module& module, const std::string& source, const std::string& path);

}  // namespace seqmatchnet
