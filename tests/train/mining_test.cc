// Mining returns only margin-violating negatives outside the negative radius, takes the
// positive nearest under the mining metric, skips queries without violations, and reuses
// the per-query negative cache.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <map>
#include <numeric>
#include <random>

#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {
namespace {

Traversal line(int64_t n, int64_t d, int64_t seed) {
  torch::manual_seed(seed);
  Traversal t;
  t.name = "t";
  t.descriptors = l2_normalise(torch::randn({n, d}));
  t.positions = torch::arange(n, torch::kFloat64).view({n, 1});
  t.seq_bounds = torch::tensor({int64_t{0}, n}).repeat({n, 1});
  return t;
}

TEST(TrainingSet, DropsQueriesWhoseWindowCrossesABoundAndListsPositives) {
  const Traversal ref = line(50, 4, 1), qry = line(50, 4, 2);
  const TrainingSet set = make_training_set(ref, qry, 5, 1.5, 10.0);
  // Centred windows of length 5 fit for frames 2..47.
  ASSERT_EQ(set.queries.size(), 46u);
  EXPECT_EQ(set.queries.front(), 2);
  EXPECT_EQ(set.queries.back(), 47);
  // Query 2 at position 2: references within 1.5 whose window fits: 2, 3 (1 does not fit).
  EXPECT_EQ(set.positives.front(), (std::vector<int64_t>{2, 3}));
  std::mt19937_64 rng(1);
  for (int64_t r : sample_potential_negatives(set, 20, 200, rng)) {
    EXPECT_GT(std::abs(r - 20), 10);
    EXPECT_TRUE(r >= 2 && r <= 47);
  }
}

class MiningTest : public ::testing::TestWithParam<TripletMetric> {};

TEST_P(MiningTest, OnlyViolatingFarNegativesNearestPositive) {
  const Traversal ref = line(200, 8, 3), qry = line(200, 8, 4);
  TrainOptions o;
  o.seq_len = 5;
  o.mining = GetParam();
  o.negatives = 10;
  o.negative_pool = 150;
  o.hard_candidates = 100;
  o.margin = 0.01;  // hinge sqrt(0.01) = 0.1
  const TrainingSet set = make_training_set(ref, qry, o.seq_len, 2.0, 20.0);
  NegativeMiner miner(set, o);
  std::vector<int64_t> chunk(set.queries.size());
  std::iota(chunk.begin(), chunk.end(), 0);
  const torch::Tensor d = miner.mining_distances(chunk, ref.descriptors, qry.descriptors);
  ASSERT_EQ(d.sizes(), (torch::IntArrayRef{200, static_cast<int64_t>(chunk.size())}));
  std::mt19937_64 rng(5);
  MiningStats stats;
  const std::vector<Triplet> triplets = miner.mine(chunk, d, rng, &stats);
  EXPECT_EQ(stats.mined + stats.skipped, static_cast<int64_t>(chunk.size()));
  EXPECT_GT(stats.mined, 0);
  std::map<int64_t, size_t> entry_of;
  for (size_t k = 0; k < set.queries.size(); ++k) entry_of[set.queries[k]] = k;
  for (const Triplet& t : triplets) {
    const size_t k = entry_of.at(t.query);
    const auto& pos = set.positives[k];
    float best = std::numeric_limits<float>::infinity();
    for (int64_t p : pos) best = std::min(best, d[p][static_cast<int64_t>(k)].item<float>());
    EXPECT_FLOAT_EQ(d[t.positive][static_cast<int64_t>(k)].item<float>(), best);
    ASSERT_LE(t.negatives.size(), 10u);
    float previous = -1;
    for (int64_t n : t.negatives) {
      EXPECT_GT(std::abs(qry.positions[t.query][0].item<double>() - ref.positions[n][0].item<double>()), 20.0);
      const float dn = d[n][static_cast<int64_t>(k)].item<float>();
      EXPECT_LT(dn, best + 0.1f) << "negative does not violate the margin";
      EXPECT_GE(dn, previous) << "negatives are hardest first";
      previous = dn;
    }
    EXPECT_EQ(miner.negative_cache().at(t.query), t.negatives);
  }
}

TEST(Mining, QueriesWithoutViolatingNegativeAreSkipped) {
  // Query = reference: the aligned positive is at distance 0, random 64-D negatives near sqrt 2,
  // far beyond the hinge sqrt(0.01) = 0.1.
  const Traversal ref = line(120, 64, 9);
  TrainOptions o;
  o.margin = 0.01;
  const TrainingSet set = make_training_set(ref, ref, o.seq_len, 0.5, 10.0);
  NegativeMiner miner(set, o);
  std::vector<int64_t> chunk(set.queries.size());
  std::iota(chunk.begin(), chunk.end(), 0);
  std::mt19937_64 rng(1);
  MiningStats stats;
  const auto triplets = miner.mine(chunk, miner.mining_distances(chunk, ref.descriptors, ref.descriptors), rng, &stats);
  EXPECT_TRUE(triplets.empty());
  EXPECT_EQ(stats.skipped, static_cast<int64_t>(chunk.size()));
  EXPECT_TRUE(miner.export_cache().numel() == 0);
}

TEST(Mining, CacheRoundTrip) {
  const Traversal ref = line(60, 8, 10), qry = line(60, 8, 11);
  TrainOptions o;
  o.negative_pool = 40;
  const TrainingSet set = make_training_set(ref, qry, o.seq_len, 1.0, 10.0);
  NegativeMiner miner(set, o), restored(set, o);
  std::vector<int64_t> chunk(set.queries.size());
  std::iota(chunk.begin(), chunk.end(), 0);
  std::mt19937_64 rng(2);
  miner.mine(chunk, miner.mining_distances(chunk, ref.descriptors, qry.descriptors), rng, nullptr);
  ASSERT_FALSE(miner.negative_cache().empty());
  restored.import_cache(miner.export_cache());
  for (const auto& [q, negatives] : miner.negative_cache()) {
    if (!negatives.empty()) {
      EXPECT_EQ(restored.negative_cache().at(q), negatives);
    }
  }
  EXPECT_TRUE(torch::equal(restored.export_cache(), miner.export_cache()));
}

INSTANTIATE_TEST_SUITE_P(Metrics, MiningTest, ::testing::Values(TripletMetric::kSingle, TripletMetric::kSeqMatch));

TEST(Mining, SequenceMetricMatchesEq3OnWindows) {
  const Traversal ref = line(40, 6, 7), qry = line(40, 6, 8);
  TrainOptions o;
  o.seq_len = 3;
  const TrainingSet set = make_training_set(ref, qry, 3, 1.0, 5.0);
  NegativeMiner miner(set, o);
  const std::vector<int64_t> chunk = {0, 7, 20};
  const torch::Tensor d = miner.mining_distances(chunk, ref.descriptors, qry.descriptors);
  for (size_t c = 0; c < chunk.size(); ++c) {
    const int64_t q = set.queries[static_cast<size_t>(chunk[c])];
    for (int64_t r : {1, 10, 38}) {
      double sum = 0;
      for (int64_t t = -1; t <= 1; ++t) sum += (ref.descriptors[r + t] - qry.descriptors[q + t]).norm().item<double>();
      EXPECT_NEAR(d[r][static_cast<int64_t>(c)].item<double>(), sum / 3, 1e-5);
    }
    EXPECT_TRUE(std::isinf(d[0][static_cast<int64_t>(c)].item<float>()));  // window does not fit
  }
}

// A refresh embeds only the query frames the chunk's windows use; the distances are those of
// embedding every frame, for both metrics.
TEST(Mining, RefreshEqualsEmbeddingEveryFrame) {
  const Traversal ref = line(60, 6, 7), qry = line(60, 6, 8);
  for (const TripletMetric metric : {TripletMetric::kSeqMatch, TripletMetric::kSingle}) {
    TrainOptions o;
    o.seq_len = 3;
    o.mining = metric;
    const TrainingSet set = make_training_set(ref, qry, 3, 1.0, 5.0);
    NegativeMiner miner(set, o);
    const std::vector<int64_t> chunk = {2, 11, 30};
    torch::manual_seed(5);
    ModelOptions random_init;
    random_init.init = TransformInit::kRandom;
    SeqMatchTransform model = make_transform(random_init, 6);
    const torch::Tensor full = miner.mining_distances(chunk, embed_frames(model, ref.descriptors, torch::kCPU),
                                                      embed_frames(model, qry.descriptors, torch::kCPU));
    EXPECT_TRUE(torch::allclose(miner.refresh(model, chunk, torch::kCPU), full, 1e-5, 1e-6)) << choice_name(metric);
  }
}

}  // namespace
}  // namespace seqmatchnet
