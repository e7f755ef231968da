#include "seqmatchnet/eval/evaluate.h"

#include <algorithm>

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
}

torch::Tensor split_sequence_distances(SeqMatchTransform model, const Traversal& reference, const Traversal& query,
                                       int64_t seq_len, const torch::Device& device) {
  const torch::Tensor ref = embed_frames(model, reference.descriptors, device);
  const torch::Tensor qry = embed_frames(model, query.descriptors, device);
  return sequence_distance_matrix(ref, qry, window_starts(reference.seq_bounds, seq_len),
                                  window_starts(query.seq_bounds, seq_len), seq_len);
}

RecallReport evaluate(SeqMatchTransform model, const SplitData& split, const EvalOptions& options, double radius,
                      const torch::Device& device) {
  const torch::Tensor distances = split_sequence_distances(model, split.reference, split.query, options.seq_len, device);
  const Retrieval top = retrieve_top_k(distances, options.recall_at.back());
  const torch::Tensor has_window = window_starts(split.query.seq_bounds, options.seq_len) >= 0;
  RecallReport report = compute_recall(top.indices, split.reference.positions, split.query.positions, has_window,
                                       options.recall_at, radius, options.radii);
  report.split = split.name;
  report.seq_len = options.seq_len;
  return report;
}

}  // namespace seqmatchnet
