#include "seqmatchnet/match/frame_distance.h"

#include "seqmatchnet/runtime/onednn_matmul.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

torch::Tensor unit_distance_from_dot(const torch::Tensor& dot) {
  return (2.0 - 2.0 * dot).clamp_min_(0.0).sqrt_();
}

torch::Tensor frame_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query) {
  const bool grad = reference.requires_grad() || query.requires_grad();
  if (const auto operands = onednn_product_operands(reference, query)) {
    // The distances written by the product itself, in float32, while each block is in cache.
    return onednn_matmul_nt(reference, query, *operands, OnednnEpilogue::kUnitDistance);
  }
  // The product in this thread's precision (runtime/precision.h); the distances always in float32.
  torch::Tensor dot = grad ? torch::matmul(reference, query.t()) : product(reference, query.t());
  if (dot.requires_grad()) return unit_distance_from_dot(dot);
  // In place on the fresh product: the out-of-place form holds three matrices of this size at once.
  return dot.mul_(-2.0).add_(2.0).clamp_min_(0.0).sqrt_();
}

torch::Tensor frame_distance_matrix_into(const torch::Tensor& reference, const torch::Tensor& query,
                                         torch::Tensor& storage) {
  if (reference.requires_grad() || query.requires_grad()) return frame_distance_matrix(reference, query);
  const int64_t n = reference.size(0), m = query.size(0);
  if (!storage.defined() || storage.numel() < n * m || storage.device() != reference.device()) {
    storage = torch::empty({n * m}, reference.options().dtype(torch::kFloat32));
  }
  torch::Tensor out = storage.narrow(0, 0, n * m).view({n, m});
  if (const auto operands = onednn_product_operands(reference, query)) {
    onednn_matmul_nt_into(reference, query, out, *operands, OnednnEpilogue::kUnitDistance);
    return out;
  }
  if (product_precision() == Precision::kFp32 && reference.scalar_type() == torch::kFloat32 &&
      query.scalar_type() == torch::kFloat32) {
    torch::matmul_out(out, reference, query.t());
  } else {
    out.copy_(product(reference, query.t()));
  }
  return out.mul_(-2.0).add_(2.0).clamp_min_(0.0).sqrt_();
}

torch::Tensor frame_distance_operand(const torch::Tensor& descriptors) {
  if (onednn_product_operands(descriptors, descriptors) == OnednnOperands::kBf16 &&
      descriptors.scalar_type() == torch::kFloat32) {
    return onednn_round_to_bf16(descriptors);
  }
  return descriptors;
}

torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).pow(2).sum(-1) + 1e-12).sqrt();
}

}  // namespace seqmatchnet
