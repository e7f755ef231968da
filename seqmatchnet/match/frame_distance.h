#pragma once
// Single-frame distances between L2-normalised descriptors: the matrix M_single of the paper.

#include <torch/torch.h>

#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

// Euclidean distance of unit vectors from their dot product: sqrt(max(2 - 2 a.b, 0)).
// The clamp absorbs rounding (a.b slightly above 1), so identical rows give 0, never NaN.
torch::Tensor unit_distance_from_dot(const torch::Tensor& dot);

// reference: [N, D], query: [M, D] float, L2-normalised rows (all-zero rows allowed: distance
// sqrt(2) to everything). Returns [N, M] float32: one batched matrix product, no per-query loop,
// in this thread's product precision (runtime/precision.h) unless a gradient is needed.
torch::Tensor frame_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query);

// The same matrix outside autograd, block by block of query frames, for loops over blocks (the
// exhaustive retrievers): the descriptors are prepared once, in this thread's product precision
// as it is at construction (in bf16: rounded and extended by match/bf16_distance_operand.h, whose
// distances are those of the rounded rows themselves), and a block can be written into storage
// the object reuses (a fresh block's pages each cost a first touch, in which the kernel clears
// them).
//
//   FrameDistanceBlocks blocks(reference, query);
//   for (...) { const torch::Tensor d = blocks.block(j0, j1, /*reuse_storage=*/true); ... }  // [N, j1 - j0]
class FrameDistanceBlocks {
 public:
  FrameDistanceBlocks(const torch::Tensor& reference, const torch::Tensor& query);

  // Distances to query frames [begin, end): [N, end - begin] float32 (float64 for float64 inputs).
  // A fresh tensor; with reuse_storage a view of this object's storage, overwritten by the next call.
  torch::Tensor block(int64_t begin, int64_t end, bool reuse_storage = false);

 private:
  enum class Path { kLibTorch, kOnednnFp32, kOnednnBf16, kLibTorchBf16 };
  Path path_ = Path::kLibTorch;
  Precision precision_;
  torch::Tensor reference_, query_;  // prepared for path_
  torch::Tensor storage_;
};

// Differentiable distance of order-aligned pairs: a, b [..., D] -> [...] ||a - b||, with a tiny
// epsilon under the root so that the gradient stays finite for identical vectors.
torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace seqmatchnet
