// The triplet loss against a hand computation, and its autograd gradient against finite
// differences through the whole batch path (window gathering, transform, Eq. 3).

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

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

// train.velocities: the anchor's distance to each reference window is the minimum over the
// slopes of Eq. 3 along that slope (frames s + round(v t) from s = clamp(i - round(v L/2))),
// computed here window by window; [1.0] is the default loss exactly.
TEST(TripletLoss, WithVelocitiesIsTheHingeOfTheMinimumOverSlopes) {
  const Traversal ref = line_traversal(30, 6, 1), qry = line_traversal(30, 6, 2);
  const int64_t L = 3;
  const TrainingSet set = make_training_set(ref, qry, L, /*positive=*/1.0, /*negative=*/5.0);
  const std::vector<Triplet> batch = {{10, 11, {20, 25, 1}}, {15, 14, {2, 28}}};
  torch::manual_seed(3);
  SeqMatchTransform model(6, 4);
  model->to(torch::kFloat64);
  const double margin = 0.3;
  EXPECT_TRUE(torch::equal(batch_loss(model, set, batch, TripletMetric::kSeqMatch, margin, torch::kCPU, {1.0}),
                           batch_loss(model, set, batch, TripletMetric::kSeqMatch, margin, torch::kCPU)));
  const std::vector<double> velocities = {1.0, 2.0, 0.5};
  const torch::NoGradGuard no_grad;
  const auto window = [&](const Traversal& t, int64_t centre, double v) -> std::optional<torch::Tensor> {
    const int64_t span = std::llround(v * (L - 1)) + 1;
    if (span > t.size()) return std::nullopt;
    const int64_t s = std::clamp<int64_t>(centre - std::llround(v * (L / 2)), 0, t.size() - span);
    std::vector<int64_t> frames;
    for (int64_t k = 0; k < L; ++k) frames.push_back(s + std::llround(v * k));
    return model->forward(t.descriptors.index_select(0, torch::tensor(frames)));
  };
  const auto distance = [&](int64_t query, int64_t reference) {
    const torch::Tensor a = *window(qry, query, 1.0);
    double best = std::numeric_limits<double>::infinity();
    for (double v : velocities) {
      if (const auto r = window(ref, reference, v)) best = std::min(best, (a - *r).norm(2, -1).mean().item<double>());
    }
    return best;
  };
  double sum = 0;
  int64_t pairs = 0;
  for (const Triplet& t : batch) {
    for (int64_t n : t.negatives) {
      sum += std::max(distance(t.query, t.positive) - distance(t.query, n) + margin, 0.0);
      ++pairs;
    }
  }
  EXPECT_NEAR(batch_loss(model, set, batch, TripletMetric::kSeqMatch, margin, torch::kCPU, velocities).item<double>(),
              sum / static_cast<double>(pairs), 1e-9);
}

}  // namespace
}  // namespace seqmatchnet
