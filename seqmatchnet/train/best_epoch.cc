#include "seqmatchnet/train/best_epoch.h"

#include <cmath>
#include <stdexcept>

namespace seqmatchnet {

nlohmann::json EpochScore::to_json() const {
  return {{"epoch", epoch}, {"pr_auc", pr_auc}, {"mean_margin", mean_margin}};
}

std::optional<EpochScore> EpochScore::from_history_entry(const nlohmann::json& entry) {
  if (!entry.is_object() || !entry.contains("val_score")) return std::nullopt;
  const nlohmann::json& s = entry["val_score"];
  EpochScore score;
  score.epoch = s.at("epoch").get<int64_t>();
  score.pr_auc = s.at("pr_auc").get<double>();
  score.mean_margin = s.at("mean_margin").get<double>();
  return score;
}

EpochScore epoch_score(int64_t epoch, const RecallReport& val) {
  if (!val.precision_recall) {
    throw std::logic_error("epoch " + std::to_string(epoch) + ": the validation report has no precision-recall");
  }
  return {epoch, val.precision_recall->auc, val.precision_recall->mean_margin};
}

bool is_new_best(const EpochScore& candidate, const std::optional<EpochScore>& best) {
  if (!best) return true;
  if (std::abs(candidate.pr_auc - best->pr_auc) > kScoreTolerance) return candidate.pr_auc > best->pr_auc;
  if (std::abs(candidate.mean_margin - best->mean_margin) > kScoreTolerance) {
    return candidate.mean_margin > best->mean_margin;
  }
  return candidate.epoch > best->epoch;
}

}  // namespace seqmatchnet
