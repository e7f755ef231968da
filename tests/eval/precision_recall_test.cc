// Match confidence and precision-recall on hand-made cases whose curve and AUC are known.

#include "seqmatchnet/eval/precision_recall.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <vector>

namespace seqmatchnet {
namespace precision_recall_test {

torch::Tensor doubles(const std::vector<double>& v) { return torch::tensor(v, torch::kFloat64); }
torch::Tensor bools(const std::vector<int>& v) { return torch::tensor(std::vector<int64_t>(v.begin(), v.end())).to(torch::kBool); }

// Four queries with a true match, accepted in confidence order T F T T: precisions at the
// correct ones 1, 2/3, 3/4, so AUC (average precision) = (1 + 2/3 + 3/4) / 4; precision is 1
// only up to the first (recall 1/4); F1 is best at the end, where P = R = 0.75.
TEST(PrecisionRecall, HandMadeCurveHasTheKnownAreaAndPoints) {
  const PrecisionRecall pr = precision_recall(doubles({0.4, 0.1, 0.9, 0.2}), bools({1, 1, 1, 0}), 4);
  EXPECT_NEAR(pr.auc, (1.0 + 2.0 / 3.0 + 0.75) / 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(pr.recall_at_100p, 0.25);
  EXPECT_NEAR(pr.max_f1, 0.75, 1e-12);
  EXPECT_EQ(pr.threshold, (std::vector<double>{0.1, 0.2, 0.4, 0.9}));
  EXPECT_EQ(pr.recall, (std::vector<double>{0.25, 0.25, 0.5, 0.75}));
  EXPECT_NEAR(pr.precision[1], 0.5, 1e-12);
  const nlohmann::json j = pr.to_json();
  EXPECT_EQ(j["curve"]["precision"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["recall_at_100p"].get<double>(), 0.25);
  // The thresholds that reach them: confidence <= 0.1 accepts the one sure right match, <= 0.9
  // all four (F1 0.75; at 0.4, P = 2/3 and R = 1/2 give 4/7).
  EXPECT_DOUBLE_EQ(pr.threshold_at_100p, 0.1);
  EXPECT_DOUBLE_EQ(pr.threshold_at_max_f1, 0.9);
  EXPECT_DOUBLE_EQ(j["threshold_at_100p"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["threshold_at_max_f1"].get<double>(), 0.9);
  // Signed margins 0.6, 0.9, 0.1 (right) and -0.8 (wrong, at 0.2).
  EXPECT_NEAR(pr.mean_margin, (0.6 + 0.9 + 0.1 - 0.8) / 4, 1e-12);
  EXPECT_NEAR(j["mean_margin"].get<double>(), 0.2, 1e-12);
}

TEST(PrecisionRecall, TheMarginTellsApartRankingsThatAreBothPerfect) {
  // Every match right and ordered: AUC 1 both times, the margin says which stands further ahead.
  const PrecisionRecall near = precision_recall(doubles({0.7, 0.8, 0.9}), bools({1, 1, 1}), 3);
  const PrecisionRecall far = precision_recall(doubles({0.1, 0.2, 0.3}), bools({1, 1, 1}), 3);
  EXPECT_DOUBLE_EQ(near.auc, 1.0);
  EXPECT_DOUBLE_EQ(far.auc, 1.0);
  EXPECT_NEAR(near.mean_margin, 0.2, 1e-12);
  EXPECT_NEAR(far.mean_margin, 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(far.threshold_at_100p, 0.3);
  // Queries without a confidence (no window) count in neither.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(precision_recall(doubles({0.1, inf}), bools({1, 0}), 1).mean_margin, 0.9, 1e-12);
}

TEST(PrecisionRecall, NoErrorFreeThresholdIsNullInJson) {
  // The surest match is wrong: no threshold accepts only right ones.
  const PrecisionRecall pr = precision_recall(doubles({0.1, 0.5}), bools({0, 1}), 1);
  EXPECT_DOUBLE_EQ(pr.recall_at_100p, 0.0);
  EXPECT_TRUE(std::isnan(pr.threshold_at_100p));
  EXPECT_TRUE(pr.to_json()["threshold_at_100p"].is_null());
  EXPECT_DOUBLE_EQ(pr.threshold_at_max_f1, 0.5);  // both accepted: P = 1/2, R = 1, F1 = 2/3
}

TEST(PrecisionRecall, PerfectRankingHasAreaOneAndQueriesWithoutTrueMatchOnlyCostPrecision) {
  EXPECT_DOUBLE_EQ(precision_recall(doubles({0.1, 0.2, 0.3}), bools({1, 1, 1}), 3).auc, 1.0);
  // A query with no true match anywhere (not in the 2 positives) accepted first: precision 1/2 and
  // 2/3 at the two correct ones.
  const PrecisionRecall pr = precision_recall(doubles({0.5, 0.05, 0.6}), bools({1, 0, 1}), 2);
  EXPECT_NEAR(pr.auc, (0.5 + 2.0 / 3.0) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(pr.recall_at_100p, 0.0);
  // Ties are accepted together; +inf never.
  const double inf = std::numeric_limits<double>::infinity();
  const PrecisionRecall tied = precision_recall(doubles({0.3, 0.3, inf}), bools({1, 0, 1}), 3);
  EXPECT_EQ(tied.threshold.size(), 1u);
  EXPECT_NEAR(tied.auc, 0.5 / 3, 1e-12);
}

// Confidence is best / best rival place (farther than the radius from the best match).
TEST(MatchConfidence, RatioToTheNearestRivalPlace) {
  // Reference positions on a line; query 0 retrieves 10, 11 (same place), 20 (rival);
  // query 1 retrieves only the same place (rival unseen: the last distance stands in);
  // query 2 has no window (padding).
  const torch::Tensor positions = torch::arange(30, torch::kFloat64).view({30, 1});
  const torch::Tensor idx = torch::tensor(std::vector<int64_t>{10, 11, 20, 5, 6, 7, -1, -1, -1}).view({3, 3});
  const float inf = std::numeric_limits<float>::infinity();
  const torch::Tensor dist = torch::tensor(std::vector<float>{0.2f, 0.3f, 0.8f, 0.5f, 0.6f, 1.0f, inf, inf, inf}).view({3, 3});
  const torch::Tensor c = match_confidence(idx, dist, positions, /*radius=*/3);
  EXPECT_NEAR(c[0].item<double>(), 0.2 / 0.8, 1e-6);
  EXPECT_NEAR(c[1].item<double>(), 0.5 / 1.0, 1e-6);
  EXPECT_TRUE(std::isinf(c[2].item<double>()));
}

}  // namespace precision_recall_test
}  // namespace seqmatchnet
