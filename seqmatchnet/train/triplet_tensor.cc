#include "seqmatchnet/train/triplet_tensor.h"

namespace seqmatchnet {

torch::Tensor flatten_triplets(const std::vector<Triplet>& triplets) {
  std::vector<int64_t> flat;
  for (const Triplet& t : triplets) {
    flat.push_back(t.query);
    flat.push_back(t.positive);
    flat.push_back(static_cast<int64_t>(t.negatives.size()));
    flat.insert(flat.end(), t.negatives.begin(), t.negatives.end());
  }
  return torch::tensor(flat, torch::kInt64);
}

std::vector<Triplet> unflatten_triplets(const torch::Tensor& flat) {
  const torch::Tensor c = flat.to(torch::kCPU, torch::kInt64).contiguous();
  const int64_t* p = c.data_ptr<int64_t>();
  const int64_t n = c.numel();
  std::vector<Triplet> out;
  for (int64_t i = 0; i + 2 < n;) {
    Triplet t;
    t.query = p[i];
    t.positive = p[i + 1];
    const int64_t count = p[i + 2];
    t.negatives.assign(p + i + 3, p + i + 3 + count);
    out.push_back(std::move(t));
    i += 3 + count;
  }
  return out;
}

}  // namespace seqmatchnet
