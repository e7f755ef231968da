#include "seqmatchnet/match/retrieval.h"

#include <algorithm>

namespace seqmatchnet {

Retrieval retrieve_top_k(const torch::Tensor& distances, int64_t k) {
  k = std::min(k, distances.size(0));
  const auto [values, indices] = torch::topk(distances, k, /*dim=*/0, /*largest=*/false, /*sorted=*/true);
  return {indices.t().contiguous(), values.t().contiguous()};
}

}  // namespace seqmatchnet
