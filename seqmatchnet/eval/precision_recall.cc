#include "seqmatchnet/eval/precision_recall.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace seqmatchnet {

namespace {

// A threshold for JSON: null when there is none (NaN would be written as null anyway, but by
// accident of the library).
nlohmann::json threshold_json(double t) { return std::isnan(t) ? nlohmann::json() : nlohmann::json(t); }

}  // namespace

nlohmann::json PrecisionRecall::to_json() const {
  return {{"auc", auc},
          {"recall_at_100p", recall_at_100p},
          {"max_f1", max_f1},
          {"threshold_at_100p", threshold_json(threshold_at_100p)},
          {"threshold_at_max_f1", threshold_json(threshold_at_max_f1)},
          {"mean_margin", mean_margin},
          {"curve", {{"precision", precision}, {"recall", recall}, {"threshold", threshold}}}};
}

torch::Tensor match_confidence(const torch::Tensor& top_indices, const torch::Tensor& top_distances,
                               const torch::Tensor& reference_positions, double radius) {
  const torch::Tensor idx = top_indices.to(torch::kCPU, torch::kLong).contiguous();
  const torch::Tensor dist = top_distances.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor pos = reference_positions.to(torch::kCPU, torch::kFloat64).contiguous();
  const int64_t m = idx.size(0), k = idx.size(1), p = pos.size(1);
  const double inf = std::numeric_limits<double>::infinity();
  torch::Tensor out = torch::full({m}, inf, torch::kFloat64);
  const int64_t* ix = idx.data_ptr<int64_t>();
  const double* d = dist.data_ptr<double>();
  const double* xy = pos.data_ptr<double>();
  double* c = out.data_ptr<double>();
  for (int64_t j = 0; j < m; ++j) {
    const int64_t best = k > 0 ? ix[j * k] : -1;
    if (best < 0 || !std::isfinite(d[j * k])) continue;
    double rival = inf, last = inf;
    for (int64_t r = 1; r < k && ix[j * k + r] >= 0 && std::isfinite(d[j * k + r]); ++r) {
      double sq = 0;
      for (int64_t a = 0; a < p; ++a) {
        const double diff = xy[ix[j * k + r] * p + a] - xy[best * p + a];
        sq += diff * diff;
      }
      last = d[j * k + r];
      if (std::sqrt(sq) > radius) {
        rival = last;
        break;
      }
    }
    if (!std::isfinite(rival)) rival = last;  // no rival place retrieved: it is at least the K-th distance away
    // Nothing to compare with (one retrieved frame, or all at distance 0): no confidence.
    c[j] = std::isfinite(rival) && rival > 0 ? std::min(1.0, d[j * k] / rival) : 1.0;
  }
  return out;
}

PrecisionRecall precision_recall(const torch::Tensor& confidence, const torch::Tensor& correct, int64_t with_true_match) {
  const torch::Tensor conf = confidence.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor ok = correct.to(torch::kCPU, torch::kBool).contiguous();
  const int64_t m = conf.size(0);
  std::vector<int64_t> order(static_cast<size_t>(m));
  std::iota(order.begin(), order.end(), 0);
  const double* c = conf.data_ptr<double>();
  const bool* hit = ok.data_ptr<bool>();
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return c[a] < c[b]; });

  PrecisionRecall out;
  int64_t with_confidence = 0;
  double margins = 0;
  for (int64_t j = 0; j < m; ++j) {
    if (!std::isfinite(c[j])) continue;
    ++with_confidence;
    margins += hit[j] ? 1.0 - c[j] : -(1.0 - c[j]);
  }
  if (with_confidence > 0) out.mean_margin = margins / static_cast<double>(with_confidence);
  if (with_true_match <= 0) return out;
  const double positives = static_cast<double>(with_true_match);
  std::vector<double> precision, recall, threshold;
  int64_t accepted = 0, true_accepted = 0;
  bool perfect = true;
  for (size_t i = 0; i < order.size();) {
    const double t = c[order[i]];
    if (!std::isfinite(t)) break;  // never accepted
    // Every query at this threshold is accepted together.
    int64_t new_true = 0;
    for (; i < order.size() && c[order[i]] == t; ++i, ++accepted) new_true += hit[order[i]] ? 1 : 0;
    true_accepted += new_true;
    const double p = static_cast<double>(true_accepted) / static_cast<double>(accepted);
    const double r = static_cast<double>(true_accepted) / positives;
    // Average precision: the precision at this threshold for each correct match it adds.
    out.auc += p * static_cast<double>(new_true) / positives;
    if (true_accepted < accepted) perfect = false;
    if (perfect) {
      out.recall_at_100p = r;
      out.threshold_at_100p = t;
    }
    if (p + r > 0 && 2 * p * r / (p + r) > out.max_f1) {
      out.max_f1 = 2 * p * r / (p + r);
      out.threshold_at_max_f1 = t;
    }
    precision.push_back(p);
    recall.push_back(r);
    threshold.push_back(t);
  }
  const size_t n = precision.size(), keep = std::min(n, PrecisionRecall::kMaxCurvePoints);
  for (size_t s = 0; s < keep; ++s) {
    const size_t at = keep == 1 ? n - 1 : s * (n - 1) / (keep - 1);
    out.precision.push_back(precision[at]);
    out.recall.push_back(recall[at]);
    out.threshold.push_back(threshold[at]);
  }
  return out;
}

}  // namespace seqmatchnet
