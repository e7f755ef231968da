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

// Differentiable distance of order-aligned pairs: a, b [..., D] -> [...] ||a - b||, with a tiny
// epsilon under the root so that the gradient stays finite for identical vectors.
torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace seqmatchnet
