#pragma once
// The single-frame stage of the shortlist (shortlist.h): a FAISS index over unit-norm reference
// descriptors that answers "the k reference frames with the largest inner product".
//
// FAISS stays behind this header (only a forward declaration leaks), so the rest of the code
// base neither includes FAISS nor depends on its index classes.

#include <cstdint>
#include <memory>

#include <torch/torch.h>

#include "seqmatchnet/match/shortlist.h"

namespace faiss {
struct Index;
}

namespace seqmatchnet {

class FrameIndex {
 public:
  // reference: [N, D] float32 CPU, L2-normalised rows. Builds (and for ivf trains) the index
  // that options.index names, with inner product as the metric. Options must be checked.
  FrameIndex(const torch::Tensor& reference, const ShortlistOptions& options);
  ~FrameIndex();
  FrameIndex(const FrameIndex&) = delete;
  FrameIndex& operator=(const FrameIndex&) = delete;

  // query: [F, D] float32 CPU. Writes the k nearest reference frames of each row into
  // labels [F * k] (nearest first, -1 where the index found fewer than k) and their inner
  // products into scores [F * k].
  void search(const torch::Tensor& query, int64_t k, int64_t* labels, float* scores) const;

  // Bytes the index holds: vectors, inverted lists and coarse centroids, or graph links.
  int64_t bytes() const;

  // ivf: the lists built and the lists searched per query frame, as resolved from the options'
  // automatic values (0 for flat and hnsw).
  int64_t nlist() const { return nlist_; }
  int64_t nprobe() const { return nprobe_; }

 private:
  std::unique_ptr<faiss::Index> quantizer_;  // ivf only: the coarse centroids
  std::unique_ptr<faiss::Index> index_;
  int64_t nlist_ = 0;
  int64_t nprobe_ = 0;
};

// The number of inverted lists an ivf index over n frames uses (options.nlist, or its default).
int64_t ivf_list_count(const ShortlistOptions& options, int64_t n);

}  // namespace seqmatchnet
