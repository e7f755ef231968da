#pragma once
// Retrieval: the reference frames nearest to each query under a distance matrix.

#include <torch/torch.h>

namespace seqmatchnet {

struct Retrieval {
  torch::Tensor indices;    // [M, K] int64 reference indices, nearest first
  torch::Tensor distances;  // [M, K] float, ascending
};

// distances: [N_ref, M_query]. Returns the K smallest per query column (K clipped to N_ref).
Retrieval retrieve_top_k(const torch::Tensor& distances, int64_t k);

}  // namespace seqmatchnet
