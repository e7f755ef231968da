// Shortlist mode: its re-ranked distances are the exhaustive sequence distances, with k >= N it
// is exhaustive top-k, on the simulated route it loses < 0.01 Recall@1 for every index at the
// defaults, and bad options name their key (in code, in YAML and through --set).

#include "seqmatchnet/match/shortlist.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <string>
#include <vector>

#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/match/retrieval.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/transform.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace shortlist_test {

using test::bounds_of;
using test::unit_rows;

// A hand-made map: reference sequences [0,15), [15,17) (shorter than L: no window), [17,40);
// query sequences [0,12), [12,30); unrelated random unit descriptors, so ranks are arbitrary and
// windows near every kind of bound are among the candidates.
struct Case {
  static constexpr int64_t L = 5;
  torch::Tensor ref = unit_rows(40, 16, 1), qry = unit_rows(30, 16, 2);
  torch::Tensor ref_bounds = bounds_of({15, 2, 23}), qry_bounds = bounds_of({12, 18});
  torch::Tensor exhaustive =
      sequence_distance_matrix(ref, qry, window_starts(ref_bounds, L), window_starts(qry_bounds, L), L);
};

ShortlistOptions with_k(int64_t k) {
  ShortlistOptions o;
  o.enabled = true;
  o.k = k;
  return o;
}

TEST(Shortlist, ReRankedDistancesAreTheExhaustiveSequenceDistances) {
  const Case c;
  ShortlistStats stats;
  const Retrieval top = shortlist_retrieve(c.ref, c.qry, c.ref_bounds, c.qry_bounds, Case::L, with_k(6), &stats);
  ASSERT_EQ(top.indices.sizes(), (torch::IntArrayRef{30, 6}));
  ASSERT_EQ(top.distances.sizes(), (torch::IntArrayRef{30, 6}));
  EXPECT_GT(stats.candidates, 30 * 6);
  EXPECT_EQ(stats.index_bytes, 40 * 16 * 4);
  for (int64_t j = 0; j < 30; ++j) {
    for (int64_t r = 0; r < 6; ++r) {
      const int64_t i = top.indices[j][r].item<int64_t>();
      ASSERT_GE(i, 0) << j;
      EXPECT_TRUE(i < 15 || i >= 17) << "a frame without a window was returned: " << i;
      EXPECT_NEAR(top.distances[j][r].item<double>(), c.exhaustive[i][j].item<double>(), 1e-5) << j << "," << r;
      if (r > 0) {
        EXPECT_LE(top.distances[j][r - 1].item<float>(), top.distances[j][r].item<float>());
      }
    }
  }
}

TEST(Shortlist, WithKAtLeastNItIsExhaustiveTopK) {
  const Case c;
  for (int64_t k : {int64_t{40}, int64_t{64}}) {
    const Retrieval top = shortlist_retrieve(c.ref, c.qry, c.ref_bounds, c.qry_bounds, Case::L, with_k(k));
    const Retrieval exact = retrieve_top_k(c.exhaustive, k);  // clipped to 40 columns
    // Same ranked distances; 38 frames have a window, the rest are padding (-1, +inf).
    EXPECT_TRUE(torch::allclose(top.distances.slice(1, 0, 40), exact.distances, 1e-5, 1e-6)) << "k=" << k;
    EXPECT_TRUE((top.indices.slice(1, 38) == -1).all().item<bool>());
    // Every frame with a window is listed once, and each at its exhaustive distance (frames that
    // share a window at a bound tie, so their order may differ from torch::topk's).
    const torch::Tensor listed = std::get<0>(top.indices.slice(1, 0, 38).sort(1));
    const torch::Tensor expected = torch::cat({torch::arange(15), torch::arange(17, 40)}).expand({30, 38});
    EXPECT_TRUE(torch::equal(listed, expected));
    const torch::Tensor at = c.exhaustive.t().gather(1, top.indices.slice(1, 0, 38));
    EXPECT_TRUE(torch::allclose(at, top.distances.slice(1, 0, 38), 1e-5, 1e-6));
  }
}

TEST(Shortlist, QueriesWithoutAWindowArePadding) {
  const Case c;
  const torch::Tensor qry_bounds = bounds_of({3, 27});  // frames 0..2: shorter than L
  const Retrieval top = shortlist_retrieve(c.ref, c.qry, c.ref_bounds, qry_bounds, Case::L, with_k(4));
  EXPECT_TRUE((top.indices.slice(0, 0, 3) == -1).all().item<bool>());
  EXPECT_TRUE(top.distances.slice(0, 0, 3).isinf().all().item<bool>());
  EXPECT_TRUE((top.indices.slice(0, 3) >= 0).all().item<bool>());
}

// ---- the simulated route: shortlist against exhaustive Recall@1 --------------------------------

class SimulatedRoute : public ::testing::TestWithParam<ShortlistIndex> {
 protected:
  static void SetUpTestSuite() {
    DataOptions d;
    d.synthetic.reference_frames = 3000;
    d.synthetic.dim = 128;
    const Dataset data = load_dataset(d);
    split_ = new SplitData{SplitName::kTest, data.reference, data.query};
    exhaustive_ = new RecallReport(evaluate(nullptr, *split_, EvalOptions{}, kRadius, torch::kCPU));
  }
  static void TearDownTestSuite() {
    delete split_;
    delete exhaustive_;
  }
  static constexpr double kRadius = 4.0;  // 2 * frame_spacing, the simulator's calibration radius
  static SplitData* split_;
  static RecallReport* exhaustive_;
};
SplitData* SimulatedRoute::split_ = nullptr;
RecallReport* SimulatedRoute::exhaustive_ = nullptr;

TEST_P(SimulatedRoute, ShortlistLosesAtMostOneHundredthOfRecallAt1AtTheDefaults) {
  EvalOptions o;
  o.shortlist.enabled = true;
  o.shortlist.index = GetParam();
  const RecallReport shortlist = evaluate(nullptr, *split_, o, kRadius, torch::kCPU);
  EXPECT_EQ(shortlist.num_queries, exhaustive_->num_queries);
  EXPECT_GT(exhaustive_->at(1), 0.4);  // sequence matching works here at all
  EXPECT_GE(shortlist.at(1), exhaustive_->at(1) - 0.01)
      << choice_name(GetParam()) << ": shortlist " << shortlist.summary() << " vs exhaustive " << exhaustive_->summary();
}

INSTANTIATE_TEST_SUITE_P(Indexes, SimulatedRoute,
                         ::testing::Values(ShortlistIndex::kFlat, ShortlistIndex::kIvf, ShortlistIndex::kHnsw));

// ---- options ----------------------------------------------------------------------------------

TEST(ShortlistOptions, DefaultsAreValidAndBadValuesNameTheirKey) {
  EXPECT_NO_THROW(ShortlistOptions{}.check("eval.shortlist"));
  const auto rejected = [](const std::string& key, auto change) {
    ShortlistOptions o;
    change(o);
    const std::string message = test::error_of([&] { o.check("eval.shortlist"); });
    EXPECT_TRUE(test::contains(message, "eval.shortlist." + key + ": expected"));
  };
  rejected("k", [](ShortlistOptions& o) { o.k = 0; });
  rejected("nlist", [](ShortlistOptions& o) { o.nlist = -1; });
  rejected("nprobe", [](ShortlistOptions& o) { o.nprobe = -1; });
  rejected("m", [](ShortlistOptions& o) { o.m = 1; });
  rejected("ef_search", [](ShortlistOptions& o) { o.ef_search = 0; });
  // The retrieval itself refuses bad options before building anything.
  ShortlistOptions bad;
  bad.k = 0;
  const Case c;
  EXPECT_TRUE(test::contains(
      test::error_of([&] { shortlist_retrieve(c.ref, c.qry, c.ref_bounds, c.qry_bounds, Case::L, bad); }),
      "eval.shortlist.k: expected K >= 1"));
}

TEST(ShortlistOptions, KMustCoverTheLargestRecallAtOnlyWhenEnabled) {
  EvalOptions o;
  o.shortlist.k = 50;  // < Recall@100 of the defaults
  EXPECT_NO_THROW(o.check("eval"));
  o.shortlist.enabled = true;
  EXPECT_TRUE(test::contains(test::error_of([&] { o.check("eval"); }),
                             "eval.shortlist.k: expected k >= the largest eval.recall_at (100)"));
  o.recall_at = {1, 5, 50};
  EXPECT_NO_THROW(o.check("eval"));
}

class ShortlistConfig : public test::TempFolderTest {
 protected:
  ShortlistConfig() : TempFolderTest("seqmatchnet_shortlist_") {}
};

TEST_F(ShortlistConfig, YamlAndSetReachTheSectionAndUnknownKeysAreErrors) {
  const std::string path = write_file("exp.yaml", "eval:\n  shortlist:\n    index: hnsw\n    ef_search: 200\n");
  const ExperimentOptions o = load_experiment(path, {"eval.shortlist.enabled=true"});
  EXPECT_TRUE(o.eval.shortlist.enabled);
  EXPECT_EQ(o.eval.shortlist.index, ShortlistIndex::kHnsw);
  EXPECT_EQ(o.eval.shortlist.ef_search, 200);
  EXPECT_EQ(o.eval.shortlist.k, 100);
  EXPECT_NE(resolved_config_yaml(o).find("shortlist"), std::string::npos);
  EXPECT_TRUE(test::contains(test::error_of([&] { load_experiment(path, {"eval.shortlist.top=5"}); }),
                             "eval.shortlist"));
  EXPECT_TRUE(test::contains(test::error_of([&] { load_experiment(path, {"eval.shortlist.index=ivfpq"}); }),
                             "eval.shortlist.index: expected flat, ivf or hnsw, got 'ivfpq'"));
}

}  // namespace shortlist_test
}  // namespace seqmatchnet
