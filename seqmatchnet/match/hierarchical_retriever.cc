#include "seqmatchnet/match/hierarchical_retriever.h"

#include <algorithm>
#include <limits>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/descriptor_retriever.h"

namespace seqmatchnet {

namespace {

// Queries re-ranked per call of sequence_distance_columns: bounds its [N_ref, chunk] output; a
// divisor of kQueryRowBlock, so that a share's chunks are the whole batch's (retrieval.h).
constexpr int64_t kRerankQueryChunk = 256;
static_assert(kQueryRowBlock % kRerankQueryChunk == 0, "a share's chunks must be the whole batch's");

class HierarchicalRetriever : public Retriever {
 public:
  HierarchicalRetriever(EmbeddedTraversal reference, EmbeddedTraversal query, HierarchicalRetrieverOptions options)
      : shortlist_reference_(std::move(reference)), shortlist_query_(std::move(query)), options_(options) {}

  Retrieval retrieve_rows(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k,
                          QueryRows rows) override {
    const int64_t n = reference.frames.size(0), m = rows.size();
    k_ = std::min(k, n);
    shortlist_k_ = std::min(options_.k, n);
    // Stage 1: the shortlist model's ranking of the rows, as deep as either stage needs.
    const Retrieval first = make_descriptor_retriever({options_.seq_len, {}})
                                ->retrieve_rows(shortlist_reference_, shortlist_query_, std::max(k_, shortlist_k_), rows);
    const torch::Tensor candidates = first.indices.slice(1, 0, shortlist_k_).to(torch::kCPU);  // [m, k]
    // Stage 2: exact sequence distances of the candidates, by chunks of queries.
    const torch::Tensor ref_starts = window_starts(reference.seq_bounds, options_.seq_len);
    const torch::Tensor query_starts = window_starts(query.seq_bounds, options_.seq_len).slice(0, rows.begin, rows.end);
    const float inf = std::numeric_limits<float>::infinity();
    torch::Tensor rerank = torch::full({m, shortlist_k_}, inf);
    for (int64_t j0 = 0; j0 < m; j0 += kRerankQueryChunk) {
      const int64_t j1 = std::min(m, j0 + kRerankQueryChunk);
      const torch::Tensor starts = query_starts.slice(0, j0, j1);
      const torch::Tensor has_window = starts >= 0;
      if (!has_window.any().item<bool>()) continue;
      const torch::Tensor windowed = has_window.nonzero().flatten();  // within the chunk
      const torch::Tensor columns = sequence_distance_columns(reference.frames, query.frames, ref_starts,
                                                              starts.index_select(0, windowed), options_.seq_len,
                                                              options_.aggregation)
                                        .to(torch::kCPU);  // [N, R]
      const torch::Tensor cand = candidates.slice(0, j0, j1).index_select(0, windowed);  // [R, k]
      const torch::Tensor d = columns.t().gather(1, cand.clamp_min(0)).masked_fill_(cand < 0, inf);
      rerank.index_copy_(0, windowed + j0, d);
    }
    // Ties broken by the smaller reference index, as the shortlist does: sort by index first.
    const auto [by_index, index_order] = candidates.sort(1);
    const torch::Tensor d_by_index = rerank.gather(1, index_order);
    const auto [sorted, order] = d_by_index.sort(/*stable=*/true, 1, /*descending=*/false);
    torch::Tensor indices = by_index.gather(1, order).masked_fill_(sorted.isinf(), -1);
    torch::Tensor distances = sorted;
    if (k_ > shortlist_k_) {  // ranks beyond the shortlist keep the first stage's order
      indices = torch::cat({indices, first.indices.slice(1, shortlist_k_, k_).to(torch::kCPU)}, 1);
      distances = torch::cat({distances, torch::full({m, k_ - shortlist_k_}, inf)}, 1);
    }
    return {indices.slice(1, 0, k_).contiguous(), distances.slice(1, 0, k_).contiguous()};
  }

  nlohmann::json parameters_used() const override {
    return {{"mode", "hierarchical"},
            {"seq_len", options_.seq_len},
            {"k", k_},
            {"shortlist_k", shortlist_k_},
            {"aggregation", choice_name(options_.aggregation)}};
  }

 private:
  EmbeddedTraversal shortlist_reference_, shortlist_query_;
  HierarchicalRetrieverOptions options_;
  int64_t k_ = 0, shortlist_k_ = 0;
};

}  // namespace

std::unique_ptr<Retriever> make_hierarchical_retriever(EmbeddedTraversal shortlist_reference,
                                                       EmbeddedTraversal shortlist_query,
                                                       const HierarchicalRetrieverOptions& options) {
  return std::make_unique<HierarchicalRetriever>(std::move(shortlist_reference), std::move(shortlist_query), options);
}

}  // namespace seqmatchnet
