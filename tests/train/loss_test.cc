// The triplet loss against a hand computation, and its autograd gradient against finite
// differences through the whole batch path (window gathering, transform, Eq. 3).

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/loss.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {
namespace {

TEST(TripletLoss, MatchesHandComputation) {
  // L = 2, D = 2. Anchor sequence a, positive p, two negatives n0, n1 of the one anchor.
  const torch::Tensor a = torch::tensor({1.0, 0.0, 0.0, 1.0}).view({1, 2, 2});
  const torch::Tensor p = torch::tensor({0.6, 0.8, 0.0, 1.0}).view({1, 2, 2});
  const torch::Tensor n = torch::tensor({0.0, 1.0, 0.0, 1.0,    // n0: frame 0 differs, frame 1 equal
                                         -1.0, 0.0, 1.0, 0.0})  // n1: both far
                              .view({2, 2, 2});
  const torch::Tensor pair = torch::tensor({int64_t{0}, int64_t{0}});
  // Eq. 3: d(a,p) = (|(0.4,-0.8)| + 0) / 2 = sqrt(0.8)/2; d(a,n0) = (sqrt 2 + 0)/2;
  // d(a,n1) = (2 + sqrt 2)/2. Margin 0.5.
  const double dap = std::sqrt(0.8) / 2, dan0 = std::sqrt(2.0) / 2, dan1 = (2 + std::sqrt(2.0)) / 2;
  const double expected = (std::max(dap - dan0 + 0.5, 0.0) + std::max(dap - dan1 + 0.5, 0.0)) / 2;
  EXPECT_NEAR(triplet_margin_loss(a, p, n, pair, TripletMetric::kSeqMatch, 0.5).item<double>(), expected, 1e-5);
  // Single: centre frame only (index L/2 = 1): d(a,p) = 0, d(a,n0) = 0, d(a,n1) = sqrt 2.
  const double expected_single = (0.5 + std::max(0.0 - std::sqrt(2.0) + 0.5, 0.0)) / 2;
  EXPECT_NEAR(triplet_margin_loss(a, p, n, pair, TripletMetric::kSingle, 0.5).item<double>(), expected_single, 1e-5);
}

Traversal line_traversal(int64_t n, int64_t d, int64_t seed) {
  torch::manual_seed(seed);
  Traversal t;
  t.name = "t";
  t.descriptors = torch::randn({n, d}, torch::kFloat64);
  t.positions = torch::arange(n, torch::kFloat64).view({n, 1});
  t.seq_bounds = torch::tensor({int64_t{0}, n}).repeat({n, 1});
  return t;
}

TEST(TripletLoss, GradientMatchesFiniteDifferences) {
  const Traversal ref = line_traversal(30, 6, 1), qry = line_traversal(30, 6, 2);
  const TrainingSet set = make_training_set(ref, qry, /*seq_len=*/3, /*positive=*/1.0, /*negative=*/5.0);
  const std::vector<Triplet> batch = {{10, 11, {20, 25, 3}}, {15, 14, {2, 28}}};
  torch::manual_seed(3);
  SeqMatchTransform model(6, 4);
  model->to(torch::kFloat64);
  const double margin = 2.0;  // large, so every pair is active and the loss is smooth here
  for (const TripletMetric metric : {TripletMetric::kSeqMatch, TripletMetric::kSingle}) {
    model->zero_grad();
    const torch::Tensor loss = batch_loss(model, set, batch, metric, margin, torch::kCPU);
    loss.backward();
    const torch::Tensor grad = model->linear()->weight.grad().clone();
    const torch::NoGradGuard no_grad;
    torch::Tensor w = model->linear()->weight;
    for (int64_t i = 0; i < w.size(0); ++i) {
      for (int64_t j = 0; j < w.size(1); ++j) {
        const double original = w[i][j].item<double>(), h = 1e-6;
        w[i][j] = original + h;
        const double up = batch_loss(model, set, batch, metric, margin, torch::kCPU).item<double>();
        w[i][j] = original - h;
        const double down = batch_loss(model, set, batch, metric, margin, torch::kCPU).item<double>();
        w[i][j] = original;
        EXPECT_NEAR(grad[i][j].item<double>(), (up - down) / (2 * h), 1e-6) << metric << " w[" << i << "][" << j << "]";
      }
    }
  }
}

}  // namespace
}  // namespace seqmatchnet
