#pragma once
// Recall@N of retrieved reference frames against position ground truth (release definition).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "seqmatchnet/eval/precision_recall.h"

namespace seqmatchnet {

struct RecallReport {
  std::string split;                 // train | val | test | "" (for match-free use)
  int64_t seq_len = 1;               // L used for retrieval
  double radius = 0;                 // localisation radius of `recall`
  int64_t num_queries = 0;           // queries with at least one true match within `radius`
  int64_t num_total = 0;             // all query frames with a window
  std::vector<int64_t> recall_at;    // N values, ascending
  std::vector<double> recall;        // share of the num_queries with a true match in their top N
  std::vector<double> radii;         // extra localisation radii
  std::vector<std::vector<double>> recall_at_radius;  // [radius][N], each with its own denominator
  nlohmann::json retrieval;          // what the retriever used (Retriever::parameters_used), or null
  std::optional<PrecisionRecall> precision_recall;  // of the best match's confidence (evaluate() fills it)

  // Recall@n; throws std::out_of_range when n is not in recall_at.
  double at(int64_t n) const;
  // {"split", "seq_len", "radius", "num_queries", "num_total", "recall": {"1": r, ...},
  //  "recall_at_radius": {"10": {"1": r, ...}, ...}, "retrieval": {...} and
  //  "precision_recall": {"auc", "recall_at_100p", "max_f1", "curve"} when set}
  nlohmann::json to_json() const;
  // One line: "R@1 0.512  R@5 0.734  R@10 ..."
  std::string summary() const;
};

// predictions: [M, K] int64 reference indices per query, nearest first (K >= max recall_at is
// not required: N beyond K counts the K available; -1 pads a row with no prediction there, as
// the shortlist does when it found fewer than K candidates). reference_positions: [N, P],
// query_positions: [M, P] float64. query_has_window: [M] bool, queries without a window are
// not evaluated. A true match is a reference frame within the radius (Euclidean over P); queries
// with no true match anywhere leave the denominator, as in the release.
RecallReport compute_recall(const torch::Tensor& predictions, const torch::Tensor& reference_positions,
                            const torch::Tensor& query_positions, const torch::Tensor& query_has_window,
                            const std::vector<int64_t>& recall_at, double radius, const std::vector<double>& radii);

// [M] float64: distance from each query position to its nearest reference position (in blocks,
// so memory stays O(block * N)).
torch::Tensor nearest_reference_distance(const torch::Tensor& reference_positions, const torch::Tensor& query_positions);

}  // namespace seqmatchnet
