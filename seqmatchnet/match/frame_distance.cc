#include "seqmatchnet/match/frame_distance.h"

namespace seqmatchnet {

torch::Tensor unit_distance_from_dot(const torch::Tensor& dot) {
  return (2.0 - 2.0 * dot).clamp_min_(0.0).sqrt_();
}

torch::Tensor frame_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query) {
  torch::Tensor dot = torch::matmul(reference, query.t());
  if (dot.requires_grad()) return unit_distance_from_dot(dot);
  // In place on the fresh product: the out-of-place form holds three matrices of this size at once.
  return dot.mul_(-2.0).add_(2.0).clamp_min_(0.0).sqrt_();
}

torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).pow(2).sum(-1) + 1e-12).sqrt();
}

}  // namespace seqmatchnet
