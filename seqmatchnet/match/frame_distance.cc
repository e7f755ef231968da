#include "seqmatchnet/match/frame_distance.h"

#include "seqmatchnet/match/bf16_distance_operand.h"
#include "seqmatchnet/runtime/onednn_matmul.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

torch::Tensor unit_distance_from_dot(const torch::Tensor& dot) {
  return (2.0 - 2.0 * dot).clamp_min_(0.0).sqrt_();
}

torch::Tensor frame_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query) {
  if (reference.requires_grad() || query.requires_grad()) {
    // Training's differentiable distances: LibTorch's product, through autograd, in float32.
    return unit_distance_from_dot(torch::matmul(reference, query.t()));
  }
  return FrameDistanceBlocks(reference, query).block(0, query.size(0), /*reuse_storage=*/false);
}

FrameDistanceBlocks::FrameDistanceBlocks(const torch::Tensor& reference, const torch::Tensor& query)
    : reference_(reference), query_(query) {
  const auto operands = onednn_product_operands(reference, query);
  if (!operands || reference.scalar_type() != torch::kFloat32 || query.scalar_type() != torch::kFloat32) return;
  if (*operands == OnednnOperands::kFp32) {
    path_ = Path::kOnednnFp32;  // the distances written by the product itself, while each block is in cache
    return;
  }
  path_ = Path::kOnednnBf16;
  reference_ = bf16_distance_operand(reference, DistanceSide::kLeft);
  query_ = bf16_distance_operand(query, DistanceSide::kRight);
}

torch::Tensor FrameDistanceBlocks::block(int64_t begin, int64_t end, bool reuse_storage) {
  const torch::NoGradGuard no_grad;
  const torch::Tensor query = query_.slice(0, begin, end);
  const int64_t n = reference_.size(0), m = query.size(0);
  torch::Tensor out;
  if (reuse_storage) {
    if (!storage_.defined() || storage_.numel() < n * m) {
      storage_ = torch::empty({n * m}, reference_.options().dtype(torch::kFloat32));
    }
    out = storage_.narrow(0, 0, n * m).view({n, m});
  } else {
    out = torch::empty({n, m}, reference_.options().dtype(torch::kFloat32));
  }
  switch (path_) {
    case Path::kOnednnFp32:
      onednn_matmul_nt_into(reference_, query, out, OnednnOperands::kFp32, OnednnEpilogue::kUnitDistance);
      return out;
    case Path::kOnednnBf16:
      onednn_matmul_nt_into(reference_, query, out, OnednnOperands::kBf16, OnednnEpilogue::kDistanceFromMinusHalfSquare);
      return out;
    case Path::kLibTorch:
      break;
  }
  // The product in this thread's precision (runtime/precision.h); the distances always in float32,
  // in place on the product (the out-of-place form holds three matrices of this size at once).
  if (product_precision() == Precision::kFp32 && reference_.scalar_type() == torch::kFloat32 &&
      query.scalar_type() == torch::kFloat32) {
    torch::matmul_out(out, reference_, query.t());
  } else {
    out.copy_(product(reference_, query.t()));
  }
  return out.mul_(-2.0).add_(2.0).clamp_min_(0.0).sqrt_();
}

torch::Tensor paired_distance(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).pow(2).sum(-1) + 1e-12).sqrt();
}

}  // namespace seqmatchnet
