#pragma once
// Small tensors that several tensor tests build: random unit rows and sequence bounds.

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {
namespace test {

// [n, d] float rows of a fixed-seed Gaussian, L2-normalised.
inline torch::Tensor unit_rows(int64_t n, int64_t d, int64_t seed) {
  torch::manual_seed(seed);
  return l2_normalise(torch::randn({n, d}));
}

// n frames of h x w x c random pixels of a fixed seed, as [n, h, w, c] uint8.
inline torch::Tensor random_pixels(int64_t n, int64_t h, int64_t w, int64_t c = 1, uint64_t seed = 3) {
  torch::manual_seed(seed);
  return torch::randint(0, 256, {n, h, w, c}, torch::kInt64).to(torch::kUInt8);
}

// [N, 2] bounds [start, end) of consecutive sequences of the given lengths.
inline torch::Tensor bounds_of(const std::vector<int64_t>& lengths) {
  std::vector<int64_t> flat;
  int64_t begin = 0;
  for (int64_t len : lengths) {
    for (int64_t i = 0; i < len; ++i) flat.insert(flat.end(), {begin, begin + len});
    begin += len;
  }
  return torch::tensor(flat, torch::kInt64).view({begin, 2});
}

// A traversal of n frames at positions 0..n-1 with 2-D descriptors and the given bounds (empty:
// one sequence): frame numbers stay visible through slicing and dropping.
inline Traversal numbered(int64_t n, const Matrix<int64_t>& bounds = {}) {
  Matrix<float> d(n, 2, 1.0f);
  Matrix<double> p(n, 1);
  for (int64_t i = 0; i < n; ++i) p(i, 0) = static_cast<double>(i);
  return make_traversal("t", d, p, bounds);
}

// Column c of a 2-D tensor as int64 values.
inline std::vector<int64_t> column(const torch::Tensor& t, int64_t c) {
  const torch::Tensor col = t.select(1, c).to(torch::kInt64).contiguous();
  return std::vector<int64_t>(col.data_ptr<int64_t>(), col.data_ptr<int64_t>() + col.numel());
}

}  // namespace test
}  // namespace seqmatchnet
