#include "seqmatchnet/match/retriever.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <vector>

#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/online_localizer.h"

namespace seqmatchnet {

torch::Tensor exhaustive_distances(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t seq_len,
                                   Aggregation aggregation, const std::vector<double>& velocities,
                                   std::optional<QueryRows> rows) {
  SequenceMatrixOptions options;
  options.aggregation = aggregation;
  torch::Tensor starts = window_starts(query.seq_bounds, seq_len);
  if (rows) starts = starts.slice(0, rows->begin, rows->end);
  return velocity_distance_matrix(reference.frames, query.frames, reference.seq_bounds, starts, seq_len, velocities,
                                  options);
}

namespace {

nlohmann::json common_parameters(const RetrieverOptions& o, int64_t k) {
  return {{"mode", choice_name(o.mode)}, {"seq_len", o.seq_len}, {"k", k}, {"velocities", o.velocities}};
}

class ExhaustiveRetriever : public Retriever {
 public:
  explicit ExhaustiveRetriever(RetrieverOptions options) : options_(std::move(options)) {}

  Retrieval retrieve_rows(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k,
                          QueryRows rows) override {
    k_ = std::min(k, reference.frames.size(0));
    return retrieve_top_k(
        exhaustive_distances(reference, query, options_.seq_len, options_.aggregation, options_.velocities, rows), k_);
  }

  nlohmann::json parameters_used() const override {
    nlohmann::json j = common_parameters(options_, k_);
    j["aggregation"] = choice_name(options_.aggregation);
    return j;
  }

 private:
  RetrieverOptions options_;
  int64_t k_ = 0;
};

class ShortlistRetriever : public Retriever {
 public:
  explicit ShortlistRetriever(RetrieverOptions options) : options_(std::move(options)) {}

  Retrieval retrieve_rows(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k,
                          QueryRows rows) override {
    // The configured k sets how many single-frame candidates each query frame gets (and so the
    // re-ranked list's length); a caller asking for more ranks widens it.
    ShortlistOptions shortlist = options_.shortlist;
    shortlist.enabled = true;
    shortlist.k = std::max(shortlist.k, k);
    Retrieval top = shortlist_retrieve(reference.frames.to(torch::kCPU), query.frames.to(torch::kCPU),
                                       reference.seq_bounds, query.seq_bounds, options_.seq_len, shortlist, &stats_,
                                       options_.velocities, rows);
    queries_ = rows.size();
    used_k_ = shortlist.k;
    // The exhaustive shape: k columns, at most N_ref.
    k_ = std::min(k, reference.frames.size(0));
    if (k_ < top.indices.size(1)) {
      top = {top.indices.slice(1, 0, k_).contiguous(), top.distances.slice(1, 0, k_).contiguous()};
    }
    return top;
  }

  nlohmann::json parameters_used() const override {
    nlohmann::json j = common_parameters(options_, k_);
    j["index"] = choice_name(options_.shortlist.index);
    j["shortlist_k"] = used_k_;
    if (options_.shortlist.index == ShortlistIndex::kIvf) {
      j["nlist"] = stats_.nlist;
      j["nprobe"] = stats_.nprobe;
    }
    if (options_.shortlist.index == ShortlistIndex::kHnsw) {
      j["m"] = options_.shortlist.m;
      j["ef_search"] = options_.shortlist.ef_search;
    }
    j["candidates_per_query"] = queries_ > 0 ? static_cast<double>(stats_.candidates) / static_cast<double>(queries_) : 0.0;
    j["index_mib"] = static_cast<double>(stats_.index_bytes) / (1 << 20);
    j["seconds"] = stats_.build_seconds + stats_.search_seconds + stats_.rerank_seconds;
    return j;
  }

 private:
  RetrieverOptions options_;
  ShortlistStats stats_;
  int64_t queries_ = 0;
  int64_t used_k_ = 0;
  int64_t k_ = 0;
};

class OnlineRetriever : public Retriever {
 public:
  explicit OnlineRetriever(RetrieverOptions options) : options_(std::move(options)) {}

  Retrieval retrieve_rows(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k,
                          QueryRows rows) override {
    OnlineLocalizer localizer(reference.frames, reference.seq_bounds, options_.seq_len, options_.velocities);
    k_ = std::min(k, reference.frames.size(0));
    torch::Tensor indices = torch::empty({rows.size(), k_}, torch::kLong), distances = torch::empty({rows.size(), k_});
    const torch::Tensor bounds = query.seq_bounds.to(torch::kCPU, torch::kLong).contiguous();
    const auto query_bounds = bounds.accessor<int64_t, 2>();
    latency_ms_.clear();
    latency_ms_.reserve(static_cast<size_t>(rows.size()));
    // A window holds the last L frames of its sequence: starting L - 1 frames before the rows (or
    // at their sequence's start) leaves the localiser as a pass over everything would.
    const int64_t first = rows.size() > 0 ? std::max(rows.begin - (options_.seq_len - 1), query_bounds[rows.begin][0])
                                          : rows.begin;
    for (int64_t j = first; j < rows.end; ++j) {
      if (j > first && query_bounds[j][0] == j) localizer.reset();  // a new query sequence starts here
      const auto start = std::chrono::steady_clock::now();
      const OnlineMatch match = localizer.localize(query.frames[j], k_);
      if (j < rows.begin) continue;  // warming up
      indices[j - rows.begin].copy_(match.indices);
      distances[j - rows.begin].copy_(match.distances);
      latency_ms_.push_back(1000.0 * seconds_since(start));
    }
    return {indices, distances};
  }

  nlohmann::json parameters_used() const override {
    nlohmann::json j = common_parameters(options_, k_);
    j["windows"] = "trailing";
    if (!latency_ms_.empty()) {
      std::vector<double> sorted = latency_ms_;
      std::sort(sorted.begin(), sorted.end());
      j["latency_ms_median"] = sorted[sorted.size() / 2];
      j["latency_ms_p95"] = sorted[sorted.size() * 95 / 100];
    }
    return j;
  }

 private:
  RetrieverOptions options_;
  std::vector<double> latency_ms_;
  int64_t k_ = 0;
};

}  // namespace

std::unique_ptr<Retriever> make_retriever(const RetrieverOptions& options) {
  check_velocities(options.velocities, "eval", "velocities");
  switch (options.mode) {
    case RetrievalMode::kShortlist:
      options.shortlist.check("eval.shortlist");
      return std::make_unique<ShortlistRetriever>(options);
    case RetrievalMode::kOnline:
      return std::make_unique<OnlineRetriever>(options);
    case RetrievalMode::kExhaustive:
      break;
  }
  return std::make_unique<ExhaustiveRetriever>(options);
}

}  // namespace seqmatchnet
