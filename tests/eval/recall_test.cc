// Recall@N on hand-made predictions, with the release's denominator (queries without any true
// match are left out) and per-radius recall.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "seqmatchnet/eval/recall.h"

namespace seqmatchnet {
namespace {

TEST(Recall, HandMadePredictions) {
  // 1-D positions: reference frames at 0, 10, 20, ..., 90; queries at 0, 21, 50, 500.
  const torch::Tensor ref = torch::arange(0, 100, 10, torch::kFloat64).view({10, 1});
  const torch::Tensor qry = torch::tensor({0.0, 21.0, 50.0, 500.0}, torch::kFloat64).view({4, 1});
  // Query 0: right at rank 1. Query 1: truth (20) at rank 3. Query 2: truth (50) never retrieved.
  // Query 3: no reference within the radius -> not counted.
  const torch::Tensor p = torch::tensor({0, 5, 6, 9, 7, 2, 1, 3, 4, 0, 1, 2}, torch::kInt64).view({4, 3});
  const torch::Tensor has_window = torch::ones({4}, torch::kBool);
  const RecallReport r = compute_recall(p, ref, qry, has_window, {1, 2, 3}, /*radius=*/2.0, /*radii=*/{30.0});
  EXPECT_EQ(r.num_total, 4);
  EXPECT_EQ(r.num_queries, 3);
  EXPECT_DOUBLE_EQ(r.at(1), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.at(2), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.at(3), 2.0 / 3.0);
  // Radius 30: query 3 still has no reference within 30 (nearest is 90 -> 410 away), 3 queries.
  // Query 0 rank 1 ok; query 1: 90 (69 away) no, 70 (49) no, 20 (1) yes -> rank 3; query 2: 10
  // (40) no, 30 (20) yes -> rank 2.
  ASSERT_EQ(r.recall_at_radius.size(), 1u);
  EXPECT_DOUBLE_EQ(r.recall_at_radius[0][0], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.recall_at_radius[0][1], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.recall_at_radius[0][2], 1.0);
  EXPECT_THROW(r.at(5), std::out_of_range);
}

TEST(Recall, QueriesWithoutWindowAreNotEvaluatedAndJsonHasTheKeys) {
  const torch::Tensor ref = torch::tensor({0.0, 1.0, 2.0}, torch::kFloat64).view({3, 1});
  const torch::Tensor qry = torch::tensor({0.0, 2.0}, torch::kFloat64).view({2, 1});
  const torch::Tensor p = torch::tensor({1, 2}, torch::kInt64).view({2, 1});
  const torch::Tensor has_window = torch::tensor({true, false});
  const RecallReport r = compute_recall(p, ref, qry, has_window, {1, 5}, 0.5, {});
  EXPECT_EQ(r.num_total, 1);
  EXPECT_EQ(r.num_queries, 1);
  EXPECT_DOUBLE_EQ(r.at(1), 0.0);
  EXPECT_DOUBLE_EQ(r.at(5), 0.0);  // N beyond K counts the K available
  const nlohmann::json j = r.to_json();
  EXPECT_EQ(j["num_queries"], 1);
  EXPECT_TRUE(j["recall"].contains("1"));
  EXPECT_TRUE(j["recall"].contains("5"));
}

TEST(Recall, NearestReferenceDistanceIsExact) {
  const torch::Tensor ref = torch::tensor({0.0, 0.0, 3.0, 4.0}, torch::kFloat64).view({2, 2});
  const torch::Tensor qry = torch::tensor({3.0, 0.0, 6.0, 8.0}, torch::kFloat64).view({2, 2});
  const torch::Tensor d = nearest_reference_distance(ref, qry);
  EXPECT_DOUBLE_EQ(d[0].item<double>(), 3.0);
  EXPECT_DOUBLE_EQ(d[1].item<double>(), 5.0);
}

}  // namespace
}  // namespace seqmatchnet
