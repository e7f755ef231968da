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
  return FrameDistanceBlocks(reference, query).block(0, query.size(0));
}

FrameDistanceBlocks::FrameDistanceBlocks(const torch::Tensor& reference, const torch::Tensor& query)
    : precision_(product_precision()), reference_(reference), query_(query.contiguous()) {
  const auto operands = onednn_product_operands(reference, query);
  if (operands == OnednnOperands::kFp32) {
    path_ = Path::kOnednnFp32;  // the distances written by the product itself, while each block is in cache
    reference_ = reference.contiguous();  // once, not once per block
    return;
  }
  const bool float32 = reference.scalar_type() == torch::kFloat32 && query.scalar_type() == torch::kFloat32;
  if (precision_ != Precision::kBf16 || !float32 || reference.requires_grad() || query.requires_grad()) return;
  // bf16: the rounded rows' own distances (match/bf16_distance_operand.h), through oneDNN with
  // float32 results where it has the matmul, else LibTorch's (CUDA, emulated CPUs), rounded to bf16.
  path_ = operands == OnednnOperands::kBf16 ? Path::kOnednnBf16 : Path::kLibTorchBf16;
  reference_ = bf16_distance_operand(reference, DistanceSide::kLeft);
  query_ = bf16_distance_operand(query, DistanceSide::kRight);
}

torch::Tensor FrameDistanceBlocks::block(int64_t begin, int64_t end, bool reuse_storage) {
  const torch::NoGradGuard no_grad;
  const torch::Tensor query = query_.slice(0, begin, end);
  const int64_t n = reference_.size(0), m = query.size(0);
  // float32, but for LibTorch's product of other types (float64 stays float64).
  const auto type = path_ == Path::kLibTorch ? reference_.scalar_type() : torch::kFloat32;
  torch::Tensor out;
  if (reuse_storage) {
    if (!storage_.defined() || storage_.numel() < n * m || storage_.scalar_type() != type) {
      storage_ = torch::empty({n * m}, reference_.options().dtype(type));
    }
    out = storage_.narrow(0, 0, n * m).view({n, m});
  } else {
    out = torch::empty({n, m}, reference_.options().dtype(type));
  }
  switch (path_) {
    case Path::kOnednnFp32:
      onednn_matmul_nt_into(reference_, query, out, OnednnOperands::kFp32, OnednnEpilogue::kUnitDistance);
      return out;
    case Path::kOnednnBf16:
      onednn_matmul_nt_into(reference_, query, out, OnednnOperands::kBf16, OnednnEpilogue::kDistanceFromMinusHalfSquare);
      return out;
    case Path::kLibTorchBf16:
      out.copy_(torch::matmul(reference_, query.t()));  // -d^2/2 in bf16, converted as it is copied
      return out.mul_(-2.0).clamp_min_(0.0).sqrt_();
    case Path::kLibTorch:
      break;
  }
  // The product in the precision of construction (runtime/precision.h); the distances in place on
  // it (the out-of-place form holds three matrices of this size at once).
  const ProductPrecisionScope scope(precision_);
  if (precision_ == Precision::kFp32 || reference_.scalar_type() != torch::kFloat32) {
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
