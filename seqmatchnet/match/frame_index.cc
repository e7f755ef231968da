#include "seqmatchnet/match/frame_index.h"

#include <algorithm>
#include <cmath>

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIVFFlat.h>

namespace seqmatchnet {

int64_t ivf_list_count(const ShortlistOptions& options, int64_t n) {
  if (options.nlist > 0) return options.nlist;
  const auto automatic = static_cast<int64_t>(std::lround(4.0 * std::sqrt(static_cast<double>(n))));
  return std::max<int64_t>(1, std::min(automatic, n / 39));
}

FrameIndex::FrameIndex(const torch::Tensor& reference, const ShortlistOptions& options) {
  const torch::Tensor x = reference.contiguous();
  const auto n = static_cast<faiss::Index::idx_t>(x.size(0));
  const auto d = static_cast<int>(x.size(1));
  if (options.index == ShortlistIndex::kIvf) {
    // FAISS's k-means needs at least one training point per list; it would throw a FaissException.
    require(ivf_list_count(options, n) <= n, "eval.shortlist", "nlist",
            "at most one list per reference frame (" + std::to_string(n) + "), got " + std::to_string(options.nlist));
    quantizer_ = std::make_unique<faiss::IndexFlatIP>(d);
    auto ivf = std::make_unique<faiss::IndexIVFFlat>(quantizer_.get(), d, ivf_list_count(options, n),
                                                     faiss::METRIC_INNER_PRODUCT);
    // FAISS trains k-means on a fixed-seed sample of at most 256 points per list: deterministic.
    ivf->cp.seed = 1234;
    ivf->verbose = false;
    const auto lists = static_cast<int64_t>(ivf->nlist);
    const int64_t probes = options.nprobe > 0 ? options.nprobe : std::max<int64_t>(32, lists / 4);
    ivf->nprobe = static_cast<size_t>(std::min(probes, lists));
    nlist_ = lists;
    nprobe_ = static_cast<int64_t>(ivf->nprobe);
    ivf->train(n, x.data_ptr<float>());
    index_ = std::move(ivf);
  } else if (options.index == ShortlistIndex::kHnsw) {
    auto hnsw = std::make_unique<faiss::IndexHNSWFlat>(d, static_cast<int>(options.m), faiss::METRIC_INNER_PRODUCT);
    hnsw->hnsw.efSearch = static_cast<int>(options.ef_search);
    index_ = std::move(hnsw);
  } else {
    index_ = std::make_unique<faiss::IndexFlatIP>(d);
  }
  index_->add(n, x.data_ptr<float>());
}

FrameIndex::~FrameIndex() {
  index_.reset();  // the ivf index refers to the quantizer: release it first
  quantizer_.reset();
}

void FrameIndex::search(const torch::Tensor& query, int64_t k, int64_t* labels, float* scores) const {
  const torch::Tensor x = query.contiguous();
  static_assert(sizeof(faiss::Index::idx_t) == sizeof(int64_t), "FAISS labels are 64-bit");
  index_->search(static_cast<faiss::Index::idx_t>(x.size(0)), x.data_ptr<float>(), static_cast<faiss::Index::idx_t>(k), scores,
                 reinterpret_cast<faiss::Index::idx_t*>(labels));
}

int64_t FrameIndex::bytes() const {
  const auto vectors = static_cast<int64_t>(index_->ntotal) * index_->d * static_cast<int64_t>(sizeof(float));
  if (const auto* ivf = dynamic_cast<const faiss::IndexIVFFlat*>(index_.get())) {
    const auto centroids = static_cast<int64_t>(ivf->nlist) * ivf->d * static_cast<int64_t>(sizeof(float));
    return vectors + static_cast<int64_t>(ivf->ntotal) * static_cast<int64_t>(sizeof(faiss::Index::idx_t)) + centroids;
  }
  if (const auto* graph = dynamic_cast<const faiss::IndexHNSW*>(index_.get())) {
    const faiss::HNSW& h = graph->hnsw;
    return vectors + static_cast<int64_t>(h.neighbors.size() * sizeof(h.neighbors[0]) +
                                          h.offsets.size() * sizeof(h.offsets[0]) + h.levels.size() * sizeof(int));
  }
  return vectors;
}

}  // namespace seqmatchnet
