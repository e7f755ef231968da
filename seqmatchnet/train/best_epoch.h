#pragma once
// Which epoch becomes best.pt: the rule that ranks epochs by their validation report.
//
// Recall@N stops telling epochs apart once the validation split saturates: on the Nordland
// frames the CNN's val Recall@1 is 0.997-1.000 from its first epoch, and a rule of "the best
// val Recall@5, the earliest of equals" made best.pt the least trained model, worse on the test
// split than last.pt. An epoch is the new best when, compared with the best so far, it has
//   1. a higher val PR-AUC (eval/precision_recall.h: how many best matches are right, and how
//      well their confidence orders the right ones before the wrong ones), or an equal one and
//   2. a higher val mean margin (PrecisionRecall::mean_margin: how far each right best match
//      stands ahead of the nearest rival place, a wrong one counted against), which keeps
//      growing after every match is right and ordered, or an equal one and
//   3. is later: equal scores go to the model trained longer.
// "Equal" is within kScoreTolerance, so that sums of the same hits in another order do not
// decide. Without a val split there is nothing to rank: every epoch is the new best, and
// best.pt is the last epoch.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/eval/recall.h"

namespace seqmatchnet {

// What the rule compares of one epoch.
struct EpochScore {
  int64_t epoch = 0;       // 1-based
  double pr_auc = 0;       // val PR-AUC at data.radius.eval
  double mean_margin = 0;  // val mean signed margin

  // {"epoch", "pr_auc", "mean_margin"}, as the history's "val_score" of the epoch.
  nlohmann::json to_json() const;
  // The score a history entry recorded ({"epoch": e, "val_score": {...}}); nullopt when it has
  // none (no val split, or a history written before scores were recorded).
  static std::optional<EpochScore> from_history_entry(const nlohmann::json& entry);
};

// Differences of the PR-AUC or the margin smaller than this are ties.
constexpr double kScoreTolerance = 1e-9;

// metrics.json's best.metric: the primary score's name, and the rule in words.
constexpr const char* kBestEpochMetric = "val_pr_auc";
constexpr const char* kBestEpochRule =
    "the highest val PR-AUC; among equal ones the highest val mean margin; among equal ones the later epoch";

// `val`: epoch `epoch`'s validation report, with its precision_recall (evaluate() fills it).
// std::logic_error when it has none.
EpochScore epoch_score(int64_t epoch, const RecallReport& val);

// Whether `candidate` is the new best against `best` (the best so far; nullopt: none yet).
bool is_new_best(const EpochScore& candidate, const std::optional<EpochScore>& best);

}  // namespace seqmatchnet
