// Retrieval and evaluation by a sequence descriptor (match/descriptor_retriever.h,
// eval/evaluate_sequence.h): nearest neighbours of the window descriptors, FAISS equal to
// exhaustive in its limit, S1 matched by sequence matching, on the simulated route.

#include "seqmatchnet/eval/evaluate_sequence.h"

#include <gtest/gtest.h>

#include <limits>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/eval/recall.h"
#include "seqmatchnet/match/descriptor_retriever.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::bounds_of;
using test::unit_rows;

constexpr int64_t kL = 5;

struct Case {
  // The 3-frame sequence of the reference and the 4-frame one of the query hold no window of 5.
  EmbeddedTraversal reference{unit_rows(60, 12, 1), bounds_of({25, 3, 32})};
  EmbeddedTraversal query{unit_rows(44, 12, 2), bounds_of({18, 4, 22})};
};

TEST(DescriptorRetriever, ExhaustiveIsTheNearestWindowDescriptorsByEuclideanDistance) {
  const Case c;
  const auto retriever = make_descriptor_retriever({kL, {}});
  const Retrieval top = retriever->retrieve(c.reference, c.query, 4);
  // By hand: Euclidean distances, windowless reference rows excluded.
  torch::Tensor d = torch::cdist(c.reference.frames, c.query.frames);
  d.slice(0, 25, 28).fill_(std::numeric_limits<float>::infinity());
  const auto [values, indices] = torch::topk(d, 4, 0, /*largest=*/false);
  for (int64_t j : {0, 5, 17, 22, 30, 43}) {
    EXPECT_TRUE(torch::equal(top.indices[j], indices.t()[j])) << "query " << j;
    EXPECT_TRUE(torch::allclose(top.distances[j], values.t()[j], 1e-4, 1e-5)) << "query " << j;
  }
  EXPECT_TRUE(((top.indices < 25) | (top.indices >= 28)).all().item<bool>());
  // Queries 18..21 have no window: nothing matches.
  EXPECT_TRUE((top.indices.slice(0, 18, 22) == -1).all().item<bool>());
  EXPECT_TRUE(top.distances.slice(0, 18, 22).isinf().all().item<bool>());
  const nlohmann::json used = retriever->parameters_used();
  EXPECT_EQ(used["mode"], "descriptor");
  EXPECT_EQ(used["search"], "exhaustive");
  EXPECT_EQ(used["seq_len"], kL);
}

TEST(DescriptorRetriever, FaissFlatEqualsExhaustive) {
  const Case c;
  const Retrieval exhaustive = make_descriptor_retriever({kL, {}})->retrieve(c.reference, c.query, 6);
  DescriptorRetrieverOptions o{kL, {}};
  o.shortlist.enabled = true;
  o.shortlist.k = 6;
  const auto faiss = make_descriptor_retriever(o);
  const Retrieval top = faiss->retrieve(c.reference, c.query, 6);
  EXPECT_TRUE(torch::equal(top.indices, exhaustive.indices));
  EXPECT_TRUE(torch::allclose(top.distances, exhaustive.distances, 1e-4, 1e-5));
  EXPECT_EQ(faiss->parameters_used()["search"], "flat");
}

class SequenceModelsOnTheRoute : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    DataOptions d;
    d.synthetic.reference_frames = 1500;
    d.synthetic.dim = 64;
    const Dataset data = load_dataset(d);
    split_ = new SplitData{SplitName::kTest, data.reference, data.query};
  }
  static void TearDownTestSuite() { delete split_; }
  static constexpr double kRadius = 4.0;
  static SplitData* split_;
};
SplitData* SequenceModelsOnTheRoute::split_ = nullptr;

TEST_F(SequenceModelsOnTheRoute, SmoothingIsNearestNeighbourOfTheWindowMeans) {
  const EvalOptions o;
  SequenceDescriptor smoothing(ModelKind::kSmoothing, 64, 0, 1, o.seq_len);
  const RecallReport r = evaluate_sequence_model(smoothing, *split_, o, kRadius, torch::kCPU);
  EXPECT_EQ(r.retrieval["mode"], "descriptor");
  EXPECT_EQ(r.retrieval["model_kind"], "smoothing");
  // The same report as the descriptor retriever over the window means computed by hand.
  const auto means = [&](const Traversal& t) {
    const torch::Tensor frames = window_frames(window_starts(t.seq_bounds, o.seq_len).clamp_min(0), o.seq_len);
    return l2_normalise(t.descriptors.index_select(0, frames.flatten()).view({frames.size(0), o.seq_len, -1}).mean(1));
  };
  const auto retriever = make_descriptor_retriever({o.seq_len, {}});
  const RecallReport by_hand = evaluate_retrieval(*retriever, {means(split_->reference), split_->reference.seq_bounds},
                                                  {means(split_->query), split_->query.seq_bounds}, *split_, o, kRadius);
  for (int64_t n : o.recall_at) EXPECT_NEAR(r.at(n), by_hand.at(n), 1e-9) << "Recall@" << n;
  EXPECT_EQ(r.num_queries, by_hand.num_queries);
}

TEST_F(SequenceModelsOnTheRoute, S1AtIdentityIsRawSequenceMatching) {
  const EvalOptions o;
  ModelOptions m;
  m.kind = ModelKind::kSeqNet;
  SequenceDescriptor s1 = make_sequence_descriptor(m, 64, 1);
  const RecallReport r = evaluate_sequence_model(s1, *split_, o, kRadius, torch::kCPU);
  const RecallReport raw = evaluate(nullptr, *split_, o, kRadius, torch::kCPU);
  EXPECT_EQ(r.retrieval["mode"], "exhaustive");
  EXPECT_EQ(r.retrieval["model_kind"], "seqnet");
  for (int64_t n : o.recall_at) EXPECT_NEAR(r.at(n), raw.at(n), 1e-9) << "Recall@" << n;
}


TEST_F(SequenceModelsOnTheRoute, OnlineModeIsTheTrailingWindowLocaliserOverEveryFrame) {
  EvalOptions o;
  o.mode = EvalMode::kOnline;
  const RecallReport r = evaluate(nullptr, *split_, o, kRadius, torch::kCPU);
  EXPECT_EQ(r.retrieval["mode"], "online");
  EXPECT_EQ(r.retrieval["windows"], "trailing");
  EXPECT_EQ(r.num_total, split_->query.size());  // every frame, the first ones with the frames they have
  // Recall@1 by hand from the online retriever's best matches.
  RetrieverOptions ro;
  ro.mode = RetrievalMode::kOnline;
  ro.seq_len = o.seq_len;
  const Retrieval top = make_retriever(ro)->retrieve(embed_traversal(nullptr, split_->reference, torch::kCPU),
                                                     embed_traversal(nullptr, split_->query, torch::kCPU), 100);
  const torch::Tensor nearest = nearest_reference_distance(split_->reference.positions, split_->query.positions);
  const torch::Tensor best = split_->reference.positions.index_select(0, top.indices.select(1, 0));
  const torch::Tensor correct = (best - split_->query.positions).norm(2, -1) <= kRadius;
  const int64_t with_true_match = (nearest <= kRadius).sum().item<int64_t>();
  EXPECT_NEAR(r.at(1), (correct & (nearest <= kRadius)).sum().item<double>() / with_true_match, 1e-12);
  // Its precision-recall is the online matches' confidence (what localize and calibration use).
  const PrecisionRecall pr = precision_recall(
      match_confidence(top.indices, top.distances, split_->reference.positions, kRadius), correct, with_true_match);
  ASSERT_TRUE(r.precision_recall.has_value());
  EXPECT_DOUBLE_EQ(r.precision_recall->auc, pr.auc);
  EXPECT_GT(pr.auc, 0);

  EvalOptions with_shortlist = o;
  with_shortlist.shortlist.enabled = true;
  EXPECT_TRUE(test::contains(test::error_of([&] { with_shortlist.check("eval"); }),
                             "eval.shortlist.enabled: expected false with eval.mode: online"));
  SequenceDescriptor smoothing(ModelKind::kSmoothing, 64, 0, 1, o.seq_len);
  EXPECT_EQ(test::error_of([&] { evaluate_sequence_model(smoothing, *split_, o, kRadius, torch::kCPU); }),
            "eval.mode: expected exhaustive for model.kind smoothing (it describes whole windows; online matches frames "
            "with trailing windows)");
}

}  // namespace
}  // namespace seqmatchnet
