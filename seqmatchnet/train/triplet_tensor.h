#pragma once
// Mined triplets as one flat int64 tensor [query, positive, count, negatives..., query, ...]:
// how checkpoints store a chunk's triplets and how data-parallel workers exchange them.

#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/train/mining.h"

namespace seqmatchnet {

torch::Tensor flatten_triplets(const std::vector<Triplet>& triplets);
std::vector<Triplet> unflatten_triplets(const torch::Tensor& flat);

}  // namespace seqmatchnet
