#include "seqmatchnet/eval/evaluate.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/retrieval.h"
#include "seqmatchnet/match/sequence_distance.h"

namespace seqmatchnet {

void EvalOptions::check(const std::string& prefix) const {
  require(seq_len >= 1, prefix, "seq_len", "a sequence length >= 1, got " + std::to_string(seq_len));
  require(!recall_at.empty(), prefix, "recall_at", "a non-empty list of N >= 1");
  for (int64_t n : recall_at) require(n >= 1, prefix, "recall_at", "every N >= 1, got " + std::to_string(n));
  require(std::is_sorted(recall_at.begin(), recall_at.end()), prefix, "recall_at", "N values in ascending order");
  for (double r : radii) require(r > 0, prefix, "radii", "positive radii, got " + std::to_string(r));
  const std::string shortlist_prefix = config_key(prefix, "shortlist");
  shortlist.check(shortlist_prefix);
  require(!shortlist.enabled || shortlist.k >= recall_at.back(), shortlist_prefix, "k",
          "k >= the largest " + config_key(prefix, "recall_at") + " (" + std::to_string(recall_at.back()) +
              ") when the shortlist is enabled, got " + std::to_string(shortlist.k));
}

torch::Tensor split_sequence_distances(SeqMatchTransform model, const Traversal& reference, const Traversal& query,
                                       int64_t seq_len, const torch::Device& device) {
  const torch::Tensor ref = embed_frames(model, reference.descriptors, device);
  const torch::Tensor qry = embed_frames(model, query.descriptors, device);
  return sequence_distance_matrix(ref, qry, window_starts(reference.seq_bounds, seq_len),
                                  window_starts(query.seq_bounds, seq_len), seq_len);
}

namespace {

// The top of each query's ranking: the shortlist's candidates, or the exhaustive matrix's best.
Retrieval top_matches(SeqMatchTransform model, const SplitData& split, const EvalOptions& options,
                      const torch::Device& device) {
  if (!options.shortlist.enabled) {
    const torch::Tensor distances =
        split_sequence_distances(model, split.reference, split.query, options.seq_len, device);
    return retrieve_top_k(distances, options.recall_at.back());
  }
  const torch::Tensor ref = embed_frames(model, split.reference.descriptors, device).to(torch::kCPU);
  const torch::Tensor qry = embed_frames(model, split.query.descriptors, device).to(torch::kCPU);
  ShortlistStats stats;
  Retrieval top = shortlist_retrieve(ref, qry, split.reference.seq_bounds, split.query.seq_bounds, options.seq_len,
                                     options.shortlist, &stats);
  spdlog::debug("shortlist ({}, k = {}): {:.1f} candidates per query, index {:.1f} MiB, {:.2f} s", options.shortlist.index,
                options.shortlist.k, static_cast<double>(stats.candidates) / std::max<int64_t>(qry.size(0), 1),
                static_cast<double>(stats.index_bytes) / (1 << 20),
                stats.build_seconds + stats.search_seconds + stats.rerank_seconds);
  return top;
}

}  // namespace

RecallReport evaluate(SeqMatchTransform model, const SplitData& split, const EvalOptions& options, double radius,
                      const torch::Device& device) {
  const Retrieval top = top_matches(model, split, options, device);
  const torch::Tensor has_window = window_starts(split.query.seq_bounds, options.seq_len) >= 0;
  RecallReport report = compute_recall(top.indices, split.reference.positions, split.query.positions, has_window,
                                       options.recall_at, radius, options.radii);
  report.split = split.name;
  report.seq_len = options.seq_len;
  return report;
}

}  // namespace seqmatchnet
