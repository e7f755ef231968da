#pragma once
// Single-frame distances between L2-normalised descriptors: the matrix M_single of the paper.

#include <torch/torch.h>

namespace seqmatchnet {

// Euclidean distance of unit vectors from their dot product: sqrt(max(2 - 2 a.b, 0)).
// The clamp absorbs rounding (a.b slightly above 1), so identical rows give 0, never NaN.
torch::Tensor unit_distance_from_dot(const torch::Tensor& dot);

// reference: [N, D], query: [M, D] float, L2-normalised rows (all-zero rows allowed: distance
// sqrt(2) to everything). Returns [N, M] float32: one batched matrix product, no per-query loop,
// in this thread's product precision (runtime/precision.h) unless a gradient is needed.
torch::Tensor frame_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query);

// The same matrix outside autograd, written into `storage` (grown when it is too small, else
// reused) and returned as a view of it, valid until the next call with that storage: for a loop
// over blocks of queries. A fresh block's pages each cost a first touch, in which the kernel
// clears them: on the 2-core VM measured, clearing `match`'s 33 MB blocks anew took ~5% of its time.
torch::Tensor frame_distance_matrix_into(const torch::Tensor& reference, const torch::Tensor& query,
                                         torch::Tensor& storage);

// The operands to pass to frame_distance_matrix for many products with the same precision: in
// bf16 through oneDNN, rounded to bfloat16 once here (rather than once per block); otherwise the
// tensor itself.
torch::Tensor frame_distance_operand(const torch::Tensor& descriptors);

// Differentiable distance of order-aligned pairs: a, b [..., D] -> [...] ||a - b||, with a tiny
// epsilon under the root so that the gradient stays finite for identical vectors.
torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace seqmatchnet
