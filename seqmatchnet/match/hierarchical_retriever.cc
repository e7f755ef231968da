#include "seqmatchnet/match/hierarchical_retriever.h"

#include <algorithm>
#include <limits>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/descriptor_retriever.h"
#include "seqmatchnet/match/frame_distance.h"

namespace seqmatchnet {

namespace {

// Queries re-ranked per call of sequence_distance_columns (the kConv2d path): bounds its
// [N_ref, chunk] output; a divisor of kQueryRowBlock, so that a share's chunks are the whole
// batch's (retrieval.h). The pairs path needs no such care: each query's candidates are its own
// products, whatever the chunk.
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
    // Stage 2: exact sequence distances of the candidates. query_starts: the rows' window starts,
    // indices into all of query.frames.
    const torch::Tensor ref_starts = window_starts(reference.seq_bounds, options_.seq_len);
    const torch::Tensor query_starts = window_starts(query.seq_bounds, options_.seq_len).slice(0, rows.begin, rows.end);
    const torch::Tensor reranked = rerank(reference, query, ref_starts, query_starts, candidates);
    // Ties broken by the smaller reference index, as the shortlist does: sort by index first.
    const auto [by_index, index_order] = candidates.sort(1);
    const torch::Tensor d_by_index = reranked.gather(1, index_order);
    const auto [sorted, order] = d_by_index.sort(/*stable=*/true, 1, /*descending=*/false);
    torch::Tensor indices = by_index.gather(1, order).masked_fill_(sorted.isinf(), -1);
    torch::Tensor distances = sorted;
    if (k_ > shortlist_k_) {  // ranks beyond the shortlist keep the first stage's order
      indices = torch::cat({indices, first.indices.slice(1, shortlist_k_, k_).to(torch::kCPU)}, 1);
      distances = torch::cat({distances, torch::full({m, k_ - shortlist_k_}, std::numeric_limits<float>::infinity())}, 1);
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
  // [m, k] sequence distances of each query's candidate windows (+inf where a query or a
  // candidate has no window), by chunks of the queries that have a window: from the candidates'
  // L frame pairs alone (candidate_pair_distances), or through the full columns when
  // aggregation is kConv2d (candidate_column_distances).
  torch::Tensor rerank(const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                       const torch::Tensor& ref_starts, const torch::Tensor& query_starts,
                       const torch::Tensor& candidates) const {
    const bool by_pairs = options_.aggregation != Aggregation::kConv2d;
    const int64_t m = candidates.size(0), k = candidates.size(1);
    // By pairs, queries per chunk such that the gathered candidate frames ([R, L, k, D] floats)
    // stay near 64 MB.
    const int64_t chunk =
        by_pairs ? std::max<int64_t>(1, (int64_t{16} << 20) / std::max<int64_t>(1, k * options_.seq_len *
                                                                                     reference.frames.size(1)))
                 : kRerankQueryChunk;
    torch::Tensor out = torch::full({m, k}, std::numeric_limits<float>::infinity());
    for (int64_t j0 = 0; j0 < m; j0 += chunk) {
      const int64_t j1 = std::min(m, j0 + chunk);
      const torch::Tensor starts = query_starts.slice(0, j0, j1);
      const torch::Tensor rows = (starts >= 0).nonzero().flatten();  // within the chunk
      if (rows.size(0) == 0) continue;
      const torch::Tensor row_starts = starts.index_select(0, rows);                  // [R]
      const torch::Tensor cand = candidates.slice(0, j0, j1).index_select(0, rows);  // [R, k]
      out.index_copy_(0, rows + j0,
                      by_pairs ? candidate_pair_distances(reference, query, ref_starts, row_starts, cand)
                               : candidate_column_distances(reference, query, ref_starts, row_starts, cand));
    }
    return out;
  }

  // [R, k] from the candidates' L order-aligned frame pairs: R k L D multiply-adds instead of the
  // N R D of full columns, which is what makes the second stage cheap. The mean of the unit
  // distances: Eq. 3 as the shifted aggregation sums it.
  torch::Tensor candidate_pair_distances(const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                                         const torch::Tensor& ref_starts, const torch::Tensor& row_starts,
                                         const torch::Tensor& cand) const {
    const int64_t r = cand.size(0), k = cand.size(1), L = options_.seq_len, d = reference.frames.size(1);
    const torch::Tensor offsets = torch::arange(L, torch::kLong);
    const torch::Tensor cand_starts = ref_starts.index_select(0, cand.clamp_min(0).flatten()).view({r, k});
    const torch::Tensor missing = (cand < 0).logical_or(cand_starts < 0);
    const torch::Tensor ref_frames = cand_starts.clamp_min(0).unsqueeze(1) + offsets.view({1, L, 1});  // [R, L, k]
    const torch::Tensor query_frames = row_starts.unsqueeze(1) + offsets.view({1, L});               // [R, L]
    const torch::Tensor refs =
        reference.frames.index_select(0, ref_frames.flatten().to(reference.frames.device())).view({r * L, k, d});
    const torch::Tensor queries =
        query.frames.index_select(0, query_frames.flatten().to(query.frames.device())).view({r * L, d, 1});
    const torch::Tensor dot = torch::bmm(refs, queries).view({r, L, k});
    return unit_distance_from_dot(dot)
        .sum(1)
        .div_(static_cast<double>(L))
        .to(torch::kCPU)
        .masked_fill_(missing, std::numeric_limits<float>::infinity());
  }

  // [R, k] gathered from the full [N, R] columns of the rows, aggregated as options_.aggregation
  // says (kConv2d: the paper's convolution).
  torch::Tensor candidate_column_distances(const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                                           const torch::Tensor& ref_starts, const torch::Tensor& row_starts,
                                           const torch::Tensor& cand) const {
    const torch::Tensor columns = sequence_distance_columns(reference.frames, query.frames, ref_starts, row_starts,
                                                            options_.seq_len, options_.aggregation)
                                      .to(torch::kCPU);  // [N, R]
    return columns.t().gather(1, cand.clamp_min(0)).masked_fill_(cand < 0, std::numeric_limits<float>::infinity());
  }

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
