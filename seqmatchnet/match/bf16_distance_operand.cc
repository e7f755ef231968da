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

}  // namespace bf16_distance_detail

torch::Tensor bf16_distance_operand(const torch::Tensor& rows, DistanceSide side) {
  using namespace bf16_distance_detail;
  if (rows.dim() != 2 || !rows.device().is_cpu() || rows.scalar_type() != torch::kFloat32) {
    throw std::invalid_argument("bf16_distance_operand: expected a 2-D float32 CPU tensor");
  }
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
