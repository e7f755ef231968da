#pragma once
// Matrix products through oneDNN's matmul directly, for what LibTorch 1.13 does not expose: a
// float32 result from bfloat16 operands, and the frame distance written by the product itself.
//
//   torch::Tensor dot = onednn_matmul_nt(reference, query, OnednnOperands::kBf16);   // [N, M] float32
//   torch::Tensor d = onednn_matmul_nt(reference, query, OnednnOperands::kBf16, OnednnEpilogue::kUnitDistance);
//
// LibTorch's own bf16 product returns bf16, so a cosine near 1 is rounded by up to ~0.004 and a
// frame lies 0.09 from its own duplicate; oneDNN (the libdnnl.so.2 LibTorch itself links) can
// accumulate and write float32, which leaves only the operands' rounding (the test bounds the
// cosines of 4096-D unit rows within 1e-3 of float32's). The epilogue turns each dot product of
// unit rows into the distance sqrt(max(0, 2 - 2 dot)) while the product's block is in cache
// (oneDNN post-ops: linear, relu, sqrt), instead of four more passes over the whole matrix.
//
// oneDNN 2.6 has a bf16 matmul only for CPUs with AVX-512 (natively with avx512_bf16 or AMX,
// where precision auto picks bf16); elsewhere onednn_bf16_matmul_available() is false and
// callers keep LibTorch's product. Float32 operands work on every CPU; on AVX-512 CPUs oneDNN's
// float32 matmul was also the faster one where measured (docs/performance.md), so retrieval uses
// it there in float32 too. That choice is a heuristic by
// instruction set (onednn_fp32_matmul_preferred()), not a measurement on each machine: a LibTorch
// built with MKL on an Intel CPU may do as well; `bench --product` times both.

#include <torch/torch.h>

namespace seqmatchnet {

enum class OnednnOperands { kFp32, kBf16 };  // the operands' type; accumulation and result are float32
// What the matmul writes of each element x of the product:
//   kNone                        x;
//   kUnitDistance                sqrt(max(0, 2 - 2 x)): the distance of two unit rows from their dot product;
//   kDistanceFromMinusHalfSquare sqrt(max(0, -2 x)): the distance from operands whose product is
//                                -d^2 / 2 (match/bf16_distance_operand.h).
enum class OnednnEpilogue { kNone, kUnitDistance, kDistanceFromMinusHalfSquare };

// Whether oneDNN has a bf16 matmul for this CPU that is not its reference (scalar) code; decided
// once, by describing one.
bool onednn_bf16_matmul_available();

// Whether oneDNN's float32 matmul for this CPU is its AVX-512 kernel (brgemm), which outruns
// LibTorch's BLAS product; on AVX2 CPUs the two ran at about the same rate, and LibTorch's is
// kept there. Decided once.
bool onednn_fp32_matmul_preferred();

// a [n, k] times b_rows [m, k] transposed: [n, m] float32, on the CPU (a and b_rows float32, any
// strides, made contiguous and for kBf16 rounded to bfloat16 first by oneDNN's reorder, some 15x
// faster than LibTorch's conversion; for kBf16 they may also be bfloat16 already, rounded once by
// the caller for many products). The epilogue applies to
// each element of the result. Throws std::invalid_argument for other shapes, devices or dtypes,
// and std::runtime_error where oneDNN has no matmul for the operands (check availability first).
torch::Tensor onednn_matmul_nt(const torch::Tensor& a, const torch::Tensor& b_rows, OnednnOperands operands,
                               OnednnEpilogue epilogue = OnednnEpilogue::kNone);

// The same, written into `out`, a contiguous float32 CPU tensor of [n, m] (std::invalid_argument
// otherwise): for a loop of products into one reused block, whose pages are then touched once.
void onednn_matmul_nt_into(const torch::Tensor& a, const torch::Tensor& b_rows, torch::Tensor& out,
                           OnednnOperands operands, OnednnEpilogue epilogue = OnednnEpilogue::kNone);

// A float32 CPU tensor rounded to bfloat16 (nearest, ties to even, as LibTorch's .to()) by
// oneDNN's reorder: an operand for many products of onednn_matmul_nt, rounded once.
torch::Tensor onednn_round_to_bf16(const torch::Tensor& t);

}  // namespace seqmatchnet
