#pragma once
// TorchScript export: a file a robot loads with torch.jit.load (Python) or torch::jit::load
// (C++) and needs nothing else of ours.
//
// The module has
//   forward(x: Tensor[..., D]) -> Tensor[..., out_dim]   L2-normalised transform (Eq. 1)
//   match(reference: Tensor[N_ref, D], query: Tensor[N_query, D]) -> Tensor[N_ref, N_query]
//       the Eq. 4 sequence distance matrix of the transformed descriptors, with the release's
//       borders (windows shifted inward at the ends); raises if either has fewer than seq_len rows
//   match_online(reference: Tensor[N, out_dim], window: Tensor[w, out_dim]) -> Tensor[N], and
//       match_online_bounded, frame_distances, match_online_distances, whole_map_bounds: trailing
//       windows of forward()'s outputs, the robot's mode, as OnlineLocalizer scores them (export_online.h)
//   verify() -> bool       recomputes `checksum` from the parameters (and seq_len, in_dim,
//                          out_dim) and compares: False means the file was damaged. Call it
//                          after torch.jit.load; the zip's CRCs are not checked by the loader.
//   compute_checksum() -> str   what verify() compares with `checksum`
//   attributes seq_len (int), in_dim (int), out_dim (int), parameters weight, bias, and
//     checksum (str)             "<name>:<numel>:<s1>:<s2>;" per parameter, two position-weighted
//                                sums of its values (as exact integers) modulo 2^31-1: any
//                                flipped bit changes them (a check against damage, not against
//                                deliberate edits)
//     parameter_sha256 (Dict[str, str])  SHA-256 of each parameter's raw float32 bytes, as
//                                hashlib.sha256(m.weight.detach().numpy().tobytes()).hexdigest()
//     seqmatchnet_version, git_commit (str)  of the seqmatchnet that exported it
//     training_config (str)      the resolved training config, YAML ("" when unknown)
//     training_data (Dict[str, str])  every data file that trained it -> its SHA-256
//     val_recall, test_recall (Dict[int, float])  N -> Recall@N of the model ({} when unknown)
//     best_epoch (int)           -1 when unknown
//     provenance (str)           JSON: all of the above and the training run's provenance
//     metadata_sha256 (str)      SHA-256 of the provenance text

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "seqmatchnet/model/transform.h"

namespace torch::jit {
struct Module;  // <torch/script.h>, which only export.cc needs
}  // namespace torch::jit

namespace seqmatchnet {

// Where an exported model came from (the attributes above).
struct ExportProvenance {
  std::string training_config;                       // YAML text; "" = unknown
  std::map<std::string, std::string> training_data;  // data file -> SHA-256
  std::map<int64_t, double> val_recall;              // N -> Recall@N on the val split
  std::map<int64_t, double> test_recall;             // N -> Recall@N on the test split
  int64_t best_epoch = -1;
  std::string provenance_json;                       // JSON object text; "" = {}
};

// Writes the TorchScript module for `model` (moved to the CPU) with sequence length `seq_len`
// to `path`, atomically.
void export_torchscript(SeqMatchTransform model, int64_t seq_len, const std::string& path,
                        const ExportProvenance& provenance = {});

// What an export says about itself (the attributes above; defaults for an export written
// before they existed).
struct ExportMetadata {
  int64_t seq_len = 0, in_dim = 0, out_dim = 0;
  bool verified = false;  // false: an export without checksums (loaded with a warning)
  std::string checksum;
  std::string seqmatchnet_version, git_commit;
  ExportProvenance provenance;
};

// A transform loaded back from an exported TorchScript file, verified: every parameter against
// its SHA-256 and verify(), the provenance against metadata_sha256.
class TorchScriptTransform {
 public:
  // One-line UserError naming the file when it is missing, damaged ("<file>: damaged: checksum
  // mismatch in weight"), a training checkpoint, or not a seqmatchnet export.
  explicit TorchScriptTransform(const std::string& path);
  ~TorchScriptTransform();
  TorchScriptTransform(TorchScriptTransform&&) noexcept;

  // descriptors [N, D] -> [N, out_dim] L2-normalised, in chunks, without gradients.
  torch::Tensor embed(const torch::Tensor& descriptors) const;
  // match(reference, query) of the module: [N_ref, N_query] sequence distances.
  torch::Tensor match(const torch::Tensor& reference, const torch::Tensor& query) const;

  int64_t seq_len() const;
  int64_t in_dim() const;
  const ExportMetadata& metadata() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What an export of any kind is (`seqmatchnet info`): a transform's (export.h) or a sequence
// descriptor's (export_sequence.h), loaded and verified as TorchScriptTransform verifies a
// transform, with the same one-line errors.
struct ExportSummary {
  ModelKind kind = ModelKind::kTransform;  // the export's `kind` attribute (absent: transform)
  int64_t kernel_size = 0;                 // seqnet's w; 0 for the other kinds
  ExportMetadata metadata;
};
ExportSummary inspect_export(const std::string& path);

// Whether a loaded TorchScript module carries what every seqmatchnet export has (seq_len,
// in_dim, and match() for a transform or `kind` for a sequence descriptor); the test every
// reader of exports applies before verifying one.
bool is_seqmatchnet_export(const torch::jit::Module& module);

}  // namespace seqmatchnet
