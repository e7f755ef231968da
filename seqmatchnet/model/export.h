#pragma once
// TorchScript export: a file a robot loads with torch.jit.load (Python) or torch::jit::load
// (C++) and needs nothing else of ours.
//
// The module has
//   forward(x: Tensor[..., D]) -> Tensor[..., out_dim]   L2-normalised transform (Eq. 1)
//   match(reference: Tensor[N_ref, D], query: Tensor[N_query, D]) -> Tensor[N_ref, N_query]
//       the Eq. 4 sequence distance matrix of the transformed descriptors, with the release's
//       borders (windows shifted inward at the ends); raises if either has fewer than seq_len rows
//   attributes seq_len (int), in_dim (int), out_dim (int), and parameters weight, bias.

#include <memory>
#include <string>

#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

// Writes the TorchScript module for `model` (moved to the CPU) with sequence length `seq_len`
// to `path`, atomically.
void export_torchscript(SeqMatchTransform model, int64_t seq_len, const std::string& path);

}  // namespace seqmatchnet

namespace seqmatchnet {

// A transform loaded back from an exported TorchScript file.
class TorchScriptTransform {
 public:
  // UserError naming the file when it is missing or not a seqmatchnet export.
  explicit TorchScriptTransform(const std::string& path);
  ~TorchScriptTransform();
  TorchScriptTransform(TorchScriptTransform&&) noexcept;

  // descriptors [N, D] -> [N, out_dim] L2-normalised, in chunks, without gradients.
  torch::Tensor embed(const torch::Tensor& descriptors) const;
  // match(reference, query) of the module: [N_ref, N_query] sequence distances.
  torch::Tensor match(const torch::Tensor& reference, const torch::Tensor& query) const;

  int64_t seq_len() const;
  int64_t in_dim() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seqmatchnet
