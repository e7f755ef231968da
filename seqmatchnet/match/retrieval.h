#pragma once
// Retrieval: the reference frames nearest to each query under a distance matrix.

#include <cstdint>

#include <torch/torch.h>

namespace seqmatchnet {

struct Retrieval {
  torch::Tensor indices;    // [M, K] int64 reference indices, nearest first
  torch::Tensor distances;  // [M, K] float, ascending
};

// The query frames [begin, end) of a traversal whose rows one retrieval answers: all of them
// (0, M), or one worker's share in a distributed evaluation (eval/shared_retrieval.h). The
// windows of these frames may read frames outside the range; the traversal holds them all.
struct QueryRows {
  int64_t begin = 0;
  int64_t end = 0;
  int64_t size() const { return end - begin; }
};

// Query rows (columns of the [N_ref, M] matrix) that the retrievers compute together, at most,
// in one product or one FAISS search: in blocks of this many (or of a power-of-two divisor of
// it) from row 0, or from the first row of a QueryRows that starts at a multiple of it. A
// distributed evaluation's shares do (eval/shared_retrieval.h), so every product of a share is
// one of the whole batch, of the same shape and inputs, and rounds the same: the shares' rows
// are the whole batch's, bit for bit. A product of another shape may round its sums differently.
// 1024 columns keep the products efficient (each re-reads the reference frames once) and the
// block's temporaries far below an N x M output.
constexpr int64_t kQueryRowBlock = 1024;

// distances: [N_ref, M_query]. Returns the K smallest per query column (K clipped to N_ref).
Retrieval retrieve_top_k(const torch::Tensor& distances, int64_t k);

}  // namespace seqmatchnet
