#pragma once
// Should the robot accept its best match? Match confidence and precision-recall.
//
// Recall@N asks whether the right place is among the first N; a robot closing loops must also
// decide whether to trust its best match at all, since a wrong loop closure is worse than none.
//
// Confidence (SeqSLAM's uniqueness test): for a query, the ratio of its best sequence distance
// to the best distance of a reference frame farther than the localisation radius from that best
// match (the nearest rival place). 0 is certain, 1 means a different place matches as well.
// When no rival is among the K retrieved frames, the K-th distance stands in for it: the rival
// is at least that far, so the ratio is an upper bound and the query only looks less certain.
//
// Precision-recall: queries are accepted in order of confidence (lowest ratio first); at each
// threshold, precision = correct accepted / accepted, recall = correct accepted / queries that
// have a true match (the Recall@N denominator). A best match is correct when it lies within the
// radius of the query, as for Recall@1. Queries with no true match anywhere can only be
// accepted wrongly, so they lower precision. AUC is the area under the stepwise curve (average
// precision: the mean of the precisions at each correct acceptance, over the queries with a
// true match).

#include <cstdint>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

namespace seqmatchnet {

struct PrecisionRecall {
  double auc = 0;             // area under the precision-recall curve (average precision)
  double recall_at_100p = 0;  // the largest recall at which every accepted match is correct
  double max_f1 = 0;          // the best F1 = 2 P R / (P + R) over thresholds
  // The confidence thresholds that reach them: accepting the matches of confidence <= the
  // threshold gives recall_at_100p (NaN when even the surest match is wrong) and max_f1 (NaN
  // when no match is right). On the scale of the radius they were computed with, so a robot
  // that uses one with `match` or `localize` must use that radius too.
  double threshold_at_100p = std::numeric_limits<double>::quiet_NaN();
  double threshold_at_max_f1 = std::numeric_limits<double>::quiet_NaN();
  // The mean signed margin over the queries with a confidence: 1 - confidence (how far, as a
  // share of the rival's distance, the best match stands ahead of the nearest rival place) for a
  // correct best match, its negative for a wrong one. It keeps resolving where the AUC is 1
  // (every match right and ordered before every wrong one): the trainer's tie-break between
  // epochs (train/best_epoch.h).
  double mean_margin = 0;
  // The curve, one point per distinct threshold (at most kMaxCurvePoints, evenly thinned).
  std::vector<double> precision, recall, threshold;

  static constexpr size_t kMaxCurvePoints = 200;
  // {"auc", "recall_at_100p", "max_f1", "threshold_at_100p", "threshold_at_max_f1" (null for
  // NaN), "mean_margin", "curve": {"precision": [...], "recall": [...], "threshold": [...]}}
  nlohmann::json to_json() const;
};

// The retrieved ranks the confidence looks for a rival place among (match, localize, eval's
// default largest Recall@N, the figures): a best match's neighbours within the radius take the
// first ranks, so K = 1 or 3 would rarely reach a rival.
inline constexpr int64_t kConfidenceRanks = 100;

// Per query [M]: the confidence ratio of its best match (see above), +inf for queries without
// a window or without any retrieved frame. top_indices, top_distances: [M, K] retrieval (nearest
// first, -1 / +inf padding); reference_positions [N, P].
torch::Tensor match_confidence(const torch::Tensor& top_indices, const torch::Tensor& top_distances,
                               const torch::Tensor& reference_positions, double radius);

// The curve from per-query confidences [M] (lower = more certain; +inf never accepted), whether
// each best match is correct [M] bool, and how many queries have a true match.
PrecisionRecall precision_recall(const torch::Tensor& confidence, const torch::Tensor& correct, int64_t with_true_match);

}  // namespace seqmatchnet
