#include "seqmatchnet/eval/evaluate.h"

#include <algorithm>
#include <limits>

#include <spdlog/spdlog.h>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/eval/shared_retrieval.h"

namespace seqmatchnet {

void EvalOptions::check(const std::string& prefix) const {
  require(seq_len >= 1, prefix, "seq_len", "a sequence length >= 1, got " + std::to_string(seq_len));
  require(!recall_at.empty(), prefix, "recall_at", "a non-empty list of N >= 1");
  for (int64_t n : recall_at) require(n >= 1, prefix, "recall_at", "every N >= 1, got " + std::to_string(n));
  require(std::is_sorted(recall_at.begin(), recall_at.end()), prefix, "recall_at", "N values in ascending order");
  for (double r : radii) require(r > 0, prefix, "radii", "positive radii, got " + std::to_string(r));
  check_velocities(velocities, prefix, "velocities");
  const std::string shortlist_prefix = config_key(prefix, "shortlist");
  shortlist.check(shortlist_prefix);
  hierarchical.check(config_key(prefix, "hierarchical"));
  require(mode != EvalMode::kOnline || !shortlist.enabled, shortlist_prefix, "enabled",
          "false with " + config_key(prefix, "mode") + ": online (the online localiser scores every map frame)");
  require(mode != EvalMode::kOnline || !hierarchical.enabled(), prefix, "mode",
          "exhaustive with " + config_key(prefix, "hierarchical") + " (HVPR re-ranks a shortlist of centred windows)");
  require(!shortlist.enabled || shortlist.k >= recall_at.back(), shortlist_prefix, "k",
          "k >= the largest " + config_key(prefix, "recall_at") + " (" + std::to_string(recall_at.back()) +
              ") when the shortlist is enabled, got " + std::to_string(shortlist.k));
}

EmbeddedTraversal embed_traversal(FrameEncoder model, const Traversal& traversal, const torch::Device& device) {
  return {embed_traversal_frames(model, traversal, device), traversal.seq_bounds};
}

RetrieverOptions eval_retriever_options(const EvalOptions& options, const MatchOptions& match) {
  RetrieverOptions r;
  r.mode = options.mode == EvalMode::kOnline ? RetrievalMode::kOnline
           : options.shortlist.enabled       ? RetrievalMode::kShortlist
                                             : RetrievalMode::kExhaustive;
  r.seq_len = options.seq_len;
  r.aggregation = match.aggregation;
  r.shortlist = options.shortlist;
  r.velocities = options.velocities;
  return r;
}

namespace {

// Precision-recall of accepting each query's best match by its confidence (precision_recall.h).
PrecisionRecall best_match_precision_recall(const Retrieval& top, const SplitData& split, const torch::Tensor& has_window,
                                            double radius, int64_t with_true_match) {
  const torch::Tensor confidence = match_confidence(top.indices, top.distances, split.reference.positions, radius)
                                       .masked_fill_(~has_window.to(torch::kCPU), std::numeric_limits<double>::infinity());
  const torch::Tensor best = top.indices.select(1, 0).to(torch::kCPU).clamp_min(0);
  const torch::Tensor ref = split.reference.positions.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor qry = split.query.positions.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor correct = (ref.index_select(0, best) - qry).norm(2, -1) <= radius;
  return precision_recall(confidence, correct, with_true_match);
}

}  // namespace

RecallReport evaluate(FrameEncoder model, const SplitData& split, const EvalOptions& options, double radius,
                      const torch::Device& device, const MatchOptions& match, Communicator* comm) {
  const std::unique_ptr<Retriever> retriever = make_retriever(eval_retriever_options(options, match));
  return evaluate_retrieval(*retriever, embed_traversal(model, split.reference, device),
                            embed_traversal(model, split.query, device), split, options, radius, comm);
}

RecallReport evaluate_retrieval(Retriever& retriever, const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                                const SplitData& split, const EvalOptions& options, double radius,
                                Communicator* comm) {
  nlohmann::json used;
  const Retrieval top = retrieve_shared(retriever, reference, query, options.recall_at.back(), comm, &used);
  // Online, every frame is localised (a sequence's first frames with the window they have).
  const torch::Tensor has_window = options.mode == EvalMode::kOnline
                                       ? torch::ones({split.query.size()}, torch::kBool)
                                       : window_starts(split.query.seq_bounds, options.seq_len) >= 0;
  RecallReport report = compute_recall(top.indices, split.reference.positions, split.query.positions, has_window,
                                       options.recall_at, radius, options.radii);
  report.precision_recall = best_match_precision_recall(top, split, has_window, radius, report.num_queries);
  report.split = choice_name(split.name);
  report.seq_len = options.seq_len;
  report.retrieval = std::move(used);
  spdlog::debug("{} split, L = {}: retrieval {}", report.split, report.seq_len, report.retrieval.dump());
  return report;
}

}  // namespace seqmatchnet
