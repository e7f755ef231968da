#pragma once
// Small tensors that several tensor tests build: random unit rows and sequence bounds.

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {
namespace test {

// [n, d] float rows of a fixed-seed Gaussian, L2-normalised.
inline torch::Tensor unit_rows(int64_t n, int64_t d, int64_t seed) {
  torch::manual_seed(seed);
  return l2_normalise(torch::randn({n, d}));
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

}  // namespace test
}  // namespace seqmatchnet
