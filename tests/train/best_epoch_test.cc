// The rule that makes an epoch best.pt (train/best_epoch.h): val PR-AUC first, the mean margin
// where the AUC ties (a saturated validation split), the later epoch where both tie.

#include "seqmatchnet/train/best_epoch.h"

#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>

namespace seqmatchnet {
namespace best_epoch_test {

TEST(BestEpoch, AHigherPrAucWinsWhateverTheMargin) {
  const EpochScore first{1, 0.90, 0.50};
  EXPECT_TRUE(is_new_best(first, std::nullopt));
  EXPECT_TRUE(is_new_best({2, 0.95, 0.10}, first));
  EXPECT_FALSE(is_new_best({2, 0.85, 0.90}, first));
}

TEST(BestEpoch, WhereThePrAucSaturatesTheMarginDecidesThenTheLaterEpoch) {
  // Every val match right from epoch 1 (AUC 1): the rule must not stop at the first epoch.
  const EpochScore first{1, 1.0, 0.30};
  EXPECT_TRUE(is_new_best({2, 1.0, 0.35}, first));
  EXPECT_FALSE(is_new_best({2, 1.0, 0.25}, first));
  EXPECT_TRUE(is_new_best({2, 1.0, 0.30}, first));  // an exact tie: the model trained longer
  // Differences below the tolerance (the same hits summed in another order) are ties.
  EXPECT_TRUE(is_new_best({3, 1.0 - kScoreTolerance / 2, 0.30 - kScoreTolerance / 2}, first));
  EXPECT_FALSE(is_new_best({3, 1.0 - 10 * kScoreTolerance, 0.90}, first));
}

TEST(BestEpoch, ScoresComeFromTheReportAndGoBackFromTheHistory) {
  RecallReport val;
  EXPECT_THROW(epoch_score(1, val), std::logic_error);  // evaluate() always fills precision_recall
  val.precision_recall = PrecisionRecall{};
  val.precision_recall->auc = 0.75;
  val.precision_recall->mean_margin = 0.125;
  const EpochScore s = epoch_score(4, val);
  EXPECT_EQ(s.epoch, 4);
  EXPECT_DOUBLE_EQ(s.pr_auc, 0.75);
  EXPECT_DOUBLE_EQ(s.mean_margin, 0.125);
  const std::optional<EpochScore> back = EpochScore::from_history_entry({{"epoch", 4}, {"val_score", s.to_json()}});
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->epoch, 4);
  EXPECT_DOUBLE_EQ(back->pr_auc, 0.75);
  EXPECT_DOUBLE_EQ(back->mean_margin, 0.125);
  EXPECT_FALSE(EpochScore::from_history_entry({{"epoch", 4}, {"loss", 0.1}}).has_value());
}

}  // namespace best_epoch_test
}  // namespace seqmatchnet
