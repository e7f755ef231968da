#include "seqmatchnet/match/bf16_distance_operand.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <ATen/Parallel.h>

namespace seqmatchnet {

namespace bf16_distance_detail {

// Nearest, ties to even (finite inputs; an infinity stays infinite).
inline uint16_t round_to_bf16(float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  bits += 0x7FFFu + ((bits >> 16) & 1u);
  return static_cast<uint16_t>(bits >> 16);
}

inline float from_bf16(uint16_t bits) {
  const uint32_t wide = static_cast<uint32_t>(bits) << 16;
  float value;
  std::memcpy(&value, &wide, sizeof value);
  return value;
}

void check_rows(const torch::Tensor& rows) {
  if (rows.dim() != 2 || rows.scalar_type() != torch::kFloat32) {
    throw std::invalid_argument("bf16_distance_operand: expected a 2-D float32 tensor");
  }
}

}  // namespace bf16_distance_detail

torch::Tensor bf16_distance_operand_by_tensor_ops(const torch::Tensor& rows, DistanceSide side) {
  bf16_distance_detail::check_rows(rows);
  const torch::NoGradGuard no_grad;
  const torch::Tensor rounded = rows.to(torch::kBFloat16);
  const torch::Tensor squared = rounded.to(torch::kFloat64).square().sum(1);
  const torch::Tensor w = (-squared / 2).to(torch::kFloat32).masked_fill_(squared == 0, -0.5);  // zero rows: |x|^2 = 1
  const torch::Tensor hi = w.to(torch::kBFloat16);
  const torch::Tensor rest = w - hi.to(torch::kFloat32);
  const torch::Tensor mid = rest.to(torch::kBFloat16);
  const torch::Tensor lo = (rest - mid.to(torch::kFloat32)).to(torch::kBFloat16);
  const torch::Tensor norms = torch::stack({hi, mid, lo}, 1);
  const torch::Tensor ones = torch::ones({rows.size(0), 3}, rounded.options());
  const torch::Tensor padding = torch::zeros({rows.size(0), 2}, rounded.options());
  return side == DistanceSide::kLeft ? torch::cat({rounded, norms, ones, padding}, 1)
                                     : torch::cat({rounded, ones, norms, padding}, 1);
}

torch::Tensor bf16_distance_operand(const torch::Tensor& rows, DistanceSide side) {
  using namespace bf16_distance_detail;
  check_rows(rows);
  if (!rows.device().is_cpu()) return bf16_distance_operand_by_tensor_ops(rows, side);
  const torch::Tensor source = rows.contiguous();
  const int64_t n = source.size(0), k = source.size(1), width = k + kBf16DistanceExtraColumns;
  torch::Tensor out = torch::empty({n, width}, source.options().dtype(torch::kBFloat16));
  const float* in = source.data_ptr<float>();
  auto* target = reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>());
  const uint16_t one = round_to_bf16(1.0f);
  // Rows are independent: 2 threads round an [8000, 4096] matrix in a few milliseconds.
  at::parallel_for(0, n, 64, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const float* x = in + i * k;
      uint16_t* y = target + i * width;
      double squared = 0;  // of the rounded row, as the product will see it
      for (int64_t j = 0; j < k; ++j) {
        y[j] = round_to_bf16(x[j]);
        const double v = from_bf16(y[j]);
        squared += v * v;
      }
      const float w = squared > 0 ? static_cast<float>(-squared / 2) : -0.5f;  // zero rows: |x|^2 = 1
      const uint16_t hi = round_to_bf16(w);
      const uint16_t mid = round_to_bf16(w - from_bf16(hi));
      const uint16_t lo = round_to_bf16(w - from_bf16(hi) - from_bf16(mid));
      uint16_t* norms = y + k + (side == DistanceSide::kLeft ? 0 : 3);
      uint16_t* ones = y + k + (side == DistanceSide::kLeft ? 3 : 0);
      norms[0] = hi;
      norms[1] = mid;
      norms[2] = lo;
      ones[0] = ones[1] = ones[2] = one;
      y[k + 6] = y[k + 7] = 0;
    }
  });
  return out;
}

}  // namespace seqmatchnet
