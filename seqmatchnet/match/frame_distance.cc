#include "seqmatchnet/match/frame_distance.h"

#include "seqmatchnet/runtime/onednn_matmul.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

torch::Tensor unit_distance_from_dot(const torch::Tensor& dot) {
  return (2.0 - 2.0 * dot).clamp_min_(0.0).sqrt_();
}

torch::Tensor frame_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query) {
  const bool grad = reference.requires_grad() || query.requires_grad();
  if (bf16_product_through_onednn(reference, query)) {
    // The distances written by the product itself, from bf16 operands, in float32.
    return onednn_matmul_nt(reference, query, OnednnOperands::kBf16, OnednnEpilogue::kUnitDistance);
  }
  // The product in this thread's precision (runtime/precision.h); the distances always in float32.
  torch::Tensor dot = grad ? torch::matmul(reference, query.t()) : product(reference, query.t());
  if (dot.requires_grad()) return unit_distance_from_dot(dot);
  // In place on the fresh product: the out-of-place form holds three matrices of this size at once.
  return dot.mul_(-2.0).add_(2.0).clamp_min_(0.0).sqrt_();
}

torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).pow(2).sum(-1) + 1e-12).sqrt();
}

}  // namespace seqmatchnet
