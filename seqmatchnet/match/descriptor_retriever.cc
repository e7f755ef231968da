#include "seqmatchnet/match/descriptor_retriever.h"

#include <algorithm>
#include <limits>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"

namespace seqmatchnet {

namespace {

class DescriptorRetriever : public Retriever {
 public:
  explicit DescriptorRetriever(DescriptorRetrieverOptions options) : options_(std::move(options)) {}

  Retrieval retrieve_rows(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k,
                          QueryRows rows) override {
    const torch::Tensor ref_valid = window_starts(reference.seq_bounds, options_.seq_len) >= 0;
    // One vector per window: the rows' own descriptors are all they need.
    const torch::Tensor query_valid =
        (window_starts(query.seq_bounds, options_.seq_len) >= 0).slice(0, rows.begin, rows.end);
    const torch::Tensor frames = query.frames.slice(0, rows.begin, rows.end);
    k_ = std::min(k, reference.frames.size(0));
    Retrieval top = options_.shortlist.enabled ? search_index(reference.frames, frames, ref_valid)
                                               : search_exhaustive(reference.frames, frames, ref_valid, query_valid);
    // Queries without a window match nothing.
    const torch::Tensor no_window = ~query_valid.to(top.indices.device()).unsqueeze(1);
    top.indices.masked_fill_(no_window, -1);
    top.distances.masked_fill_(no_window, std::numeric_limits<float>::infinity());
    return top;
  }

  nlohmann::json parameters_used() const override {
    nlohmann::json j = {{"mode", "descriptor"}, {"seq_len", options_.seq_len}, {"k", k_}};
    j["search"] = options_.shortlist.enabled ? choice_name(options_.shortlist.index) : std::string("exhaustive");
    if (options_.shortlist.enabled) j["candidates_per_query"] = used_k_;
    return j;
  }

 private:
  Retrieval search_exhaustive(const torch::Tensor& reference, const torch::Tensor& query, const torch::Tensor& ref_valid,
                              const torch::Tensor& query_valid) {
    const torch::NoGradGuard no_grad;
    // In blocks of kQueryRowBlock query columns, so that a share's products are the whole
    // batch's (retrieval.h).
    const int64_t m = query.size(0);
    torch::Tensor d = torch::empty({reference.size(0), m}, reference.options());
    FrameDistanceBlocks blocks(reference, query);  // both sides prepared once
    for (int64_t j0 = 0; j0 < m; j0 += kQueryRowBlock) {
      const int64_t j1 = std::min(m, j0 + kQueryRowBlock);
      d.slice(1, j0, j1).copy_(blocks.block(j0, j1, /*reuse_storage=*/true));
    }
    const float inf = std::numeric_limits<float>::infinity();
    d.masked_fill_(~ref_valid.to(d.device()).unsqueeze(1), inf);
    d.masked_fill_(~query_valid.to(d.device()).unsqueeze(0), inf);
    return retrieve_top_k(d, k_);
  }

  // The shortlist with L = 1 over the reference frames that have a window (each row its own
  // sequence of one frame): FAISS top-k, re-ranked by the exact distance; indices mapped back.
  Retrieval search_index(const torch::Tensor& reference, const torch::Tensor& query, const torch::Tensor& ref_valid) {
    const torch::Tensor rows = ref_valid.to(torch::kCPU).nonzero().flatten();
    const torch::Tensor ref = reference.to(torch::kCPU).index_select(0, rows).contiguous();
    const torch::Tensor q = query.to(torch::kCPU).contiguous();
    const auto own_bounds = [](int64_t n) {
      const torch::Tensor i = torch::arange(n, torch::kLong);
      return torch::stack({i, i + 1}, 1);
    };
    ShortlistOptions shortlist = options_.shortlist;
    shortlist.k = std::max(shortlist.k, k_);
    used_k_ = shortlist.k;
    Retrieval top = shortlist_retrieve(ref, q, own_bounds(ref.size(0)), own_bounds(q.size(0)), 1, shortlist);
    const torch::Tensor found = top.indices >= 0;
    torch::Tensor indices = rows.index_select(0, top.indices.clamp_min(0).flatten()).view_as(top.indices);
    indices.masked_fill_(~found, -1);
    const int64_t keep = std::min(k_, indices.size(1));
    return {indices.slice(1, 0, keep).contiguous(), top.distances.slice(1, 0, keep).contiguous()};
  }

  DescriptorRetrieverOptions options_;
  int64_t k_ = 0;
  int64_t used_k_ = 0;
};

}  // namespace

std::unique_ptr<Retriever> make_descriptor_retriever(const DescriptorRetrieverOptions& options) {
  if (options.shortlist.enabled) options.shortlist.check("eval.shortlist");
  return std::make_unique<DescriptorRetriever>(options);
}

}  // namespace seqmatchnet
