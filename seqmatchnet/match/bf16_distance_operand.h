#pragma once
// bfloat16 operands whose product is a squared Euclidean distance, not a dot product.
//
// The frame distance of unit rows is sqrt(2 - 2 a.b). With bf16 operands that formula is wrong
// by the rounding of the norms: a rounded unit row has |a~|^2 = 1 +- ~2^-8, so a frame lies
// 0.04-0.09 from its own duplicate, and every distance near 0 (the best matches, where place
// recognition decides) carries that absolute error. The distance of the rounded rows themselves,
// |a~|^2 + |b~|^2 - 2 a~.b~, errs only in proportion to the distance. These operands carry the norms
// into the product: each row is rounded to bf16 and extended by kBf16DistanceExtraColumns,
//
//   left  (reference) rows: [a~, w_hi, w_mid, w_lo, 1, 1, 1, 0, 0]
//   right (query) rows:     [b~, 1, 1, 1, w_hi, w_mid, w_lo, 0, 0]
//
// where w = -|x~|^2 / 2 in float32 is split into three bf16 parts (24 bits, float32's mantissa), so
// that left . right = a~.b~ - |a~|^2/2 - |b~|^2/2 = -d^2 / 2 with float32 accumulation, and the
// matmul's epilogue writes d = sqrt(max(0, -2 x)) (runtime/onednn_matmul.h,
// OnednnEpilogue::kDistanceFromMinusHalfSquare), or where LibTorch multiplies them (CUDA, CPUs
// without oneDNN's bf16 matmul) -d^2/2 rounded to bf16, still an error in proportion to d^2. An
// all-zero row counts as |x|^2 = 1, so that it lies sqrt(2) from every unit row (up to that row's
// rounded norm) and from another zero row, as in float32. The two padding columns make the width
// k + 8; they cost nothing measurable (a width a little past a power of two even ran faster).
//
// Rounding is to nearest, ties to even, as LibTorch's .to(torch::kBFloat16) and oneDNN's reorder.

#include <torch/torch.h>

namespace seqmatchnet {

enum class DistanceSide { kLeft, kRight };

inline constexpr int64_t kBf16DistanceExtraColumns = 8;

// rows: [n, k] float32, finite (descriptors are checked on reading), on any device. Returns
// [n, k + 8] bf16 on the same device (on the CPU by one pass over the rows, elsewhere by the
// tensor operations below).
torch::Tensor bf16_distance_operand(const torch::Tensor& rows, DistanceSide side);

// The same operand by LibTorch's tensor operations (for CUDA; on the CPU the tests compare it
// with the pass above): the same rounding, norms summed in float64 in another order.
torch::Tensor bf16_distance_operand_by_tensor_ops(const torch::Tensor& rows, DistanceSide side);

}  // namespace seqmatchnet
