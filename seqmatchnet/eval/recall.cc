#include "seqmatchnet/eval/recall.h"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace seqmatchnet {

double RecallReport::at(int64_t n) const {
  for (size_t i = 0; i < recall_at.size(); ++i) {
    if (recall_at[i] == n) return recall[i];
  }
  throw std::out_of_range("Recall@" + std::to_string(n) + " was not computed");
}

namespace {

std::string number_key(double r) {
  return r == static_cast<double>(static_cast<int64_t>(r)) ? std::to_string(static_cast<int64_t>(r)) : fmt::format("{}", r);
}

}  // namespace

nlohmann::json RecallReport::to_json() const {
  nlohmann::json j;
  j["split"] = split;
  j["seq_len"] = seq_len;
  j["radius"] = radius;
  j["num_queries"] = num_queries;
  j["num_total"] = num_total;
  nlohmann::json r = nlohmann::json::object();
  for (size_t i = 0; i < recall_at.size(); ++i) r[std::to_string(recall_at[i])] = recall[i];
  j["recall"] = r;
  nlohmann::json by_radius = nlohmann::json::object();
  for (size_t k = 0; k < radii.size(); ++k) {
    nlohmann::json row = nlohmann::json::object();
    for (size_t i = 0; i < recall_at.size(); ++i) row[std::to_string(recall_at[i])] = recall_at_radius[k][i];
    by_radius[number_key(radii[k])] = row;
  }
  j["recall_at_radius"] = by_radius;
  if (!retrieval.is_null()) j["retrieval"] = retrieval;
  if (precision_recall) j["precision_recall"] = precision_recall->to_json();
  return j;
}

std::string RecallReport::summary() const {
  std::ostringstream s;
  for (size_t i = 0; i < recall_at.size(); ++i) s << (i ? "  " : "") << fmt::format("R@{} {:.3f}", recall_at[i], recall[i]);
  return s.str();
}

torch::Tensor nearest_reference_distance(const torch::Tensor& reference_positions, const torch::Tensor& query_positions) {
  const int64_t block = std::max<int64_t>(1, (int64_t{1} << 24) / std::max<int64_t>(reference_positions.size(0), 1));
  std::vector<torch::Tensor> parts;
  for (int64_t j = 0; j < query_positions.size(0); j += block) {
    parts.push_back(std::get<0>(torch::cdist(query_positions.slice(0, j, j + block), reference_positions).min(1)));
  }
  return parts.empty() ? torch::empty({0}, torch::kFloat64) : torch::cat(parts);
}

namespace {

// [M, K] bool: predicted reference k of query j lies within `radius` of the query.
std::vector<double> recall_for_radius(const torch::Tensor& predicted_distance, const torch::Tensor& evaluated,
                                      const std::vector<int64_t>& recall_at, double radius, int64_t* denominator) {
  const torch::Tensor hit = (predicted_distance <= radius).index({evaluated});
  *denominator = hit.size(0);
  std::vector<double> out;
  for (int64_t n : recall_at) {
    const int64_t k = std::min<int64_t>(n, hit.size(1));
    const double correct = hit.size(0) == 0 ? 0.0 : hit.slice(1, 0, k).any(1).sum().item<double>();
    out.push_back(hit.size(0) == 0 ? 0.0 : correct / static_cast<double>(hit.size(0)));
  }
  return out;
}

}  // namespace

RecallReport compute_recall(const torch::Tensor& predictions, const torch::Tensor& reference_positions,
                            const torch::Tensor& query_positions, const torch::Tensor& query_has_window,
                            const std::vector<int64_t>& recall_at, double radius, const std::vector<double>& radii) {
  const torch::Tensor ref_pos = reference_positions.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor q_pos = query_positions.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor pred = predictions.to(torch::kCPU);
  const int64_t m = pred.size(0), k = pred.size(1);
  const torch::Tensor predicted = ref_pos.index_select(0, pred.clamp_min(0).flatten()).view({m, k, -1});
  // Padding (-1: no candidate) is infinitely far, so it is never a true match.
  const torch::Tensor predicted_distance =
      (predicted - q_pos.unsqueeze(1)).norm(2, -1).masked_fill_(pred < 0, std::numeric_limits<double>::infinity());
  const torch::Tensor nearest = nearest_reference_distance(ref_pos, q_pos);
  const torch::Tensor has_window = query_has_window.to(torch::kCPU);

  RecallReport report;
  report.radius = radius;
  report.recall_at = recall_at;
  report.radii = radii;
  report.num_total = has_window.sum().item<int64_t>();
  report.recall = recall_for_radius(predicted_distance, has_window & (nearest <= radius), recall_at, radius,
                                    &report.num_queries);
  for (double r : radii) {
    int64_t ignored = 0;
    report.recall_at_radius.push_back(recall_for_radius(predicted_distance, has_window & (nearest <= r), recall_at, r, &ignored));
  }
  return report;
}

}  // namespace seqmatchnet
