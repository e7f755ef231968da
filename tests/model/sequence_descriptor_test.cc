// Smoothing, Delta and SeqNet (model/sequence_descriptor.h) against hand computations, over the
// centred windows of data/windows.h, and the model section's validation.

#include "seqmatchnet/model/sequence_descriptor.h"

#include <gtest/gtest.h>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/experiment/experiment_options.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

// Three frames of D = 2: x0 = (1, 0), x1 = (2, 0), x2 = (0, 3), as one window [1, 3, 2].
torch::Tensor three_frames() { return torch::tensor({1.0f, 0.0f, 2.0f, 0.0f, 0.0f, 3.0f}).view({1, 3, 2}); }

void expect_rows(const torch::Tensor& actual, const torch::Tensor& expected) {
  ASSERT_EQ(actual.sizes(), expected.sizes());
  EXPECT_TRUE(torch::allclose(actual, expected, 1e-5, 1e-6)) << actual << "\nexpected\n" << expected;
}

TEST(SequenceDescriptor, SmoothingIsTheNormalisedMean) {
  // mean = (1, 1) -> (1, 1) / sqrt(2).
  SequenceDescriptor m(ModelKind::kSmoothing, 2, 0, 1, 3);
  const float r = 1.0f / std::sqrt(2.0f);
  expect_rows(m->forward(three_frames()), torch::tensor({r, r}).view({1, 2}));
  EXPECT_EQ(m->out_dim(), 2);
  EXPECT_TRUE(m->parameters().empty());
}

TEST(SequenceDescriptor, DeltaWeightsAreTheReleases) {
  expect_rows(delta_weights(5), torch::tensor({-0.4f, -0.4f, 0.4f, 0.4f, 0.4f}));
  expect_rows(delta_weights(4), torch::tensor({-0.5f, -0.5f, 0.5f, 0.5f}));
  expect_rows(delta_weights(3), torch::tensor({-2.0f / 3, 2.0f / 3, 2.0f / 3}));
}

TEST(SequenceDescriptor, DeltaIsTheNormalisedWeightedSum) {
  // -2/3 (1, 0) + 2/3 (2, 0) + 2/3 (0, 3) = (2/3, 2); its norm is sqrt(40) / 3.
  SequenceDescriptor m(ModelKind::kDelta, 2, 0, 1, 3);
  const float n = std::sqrt(40.0f) / 3.0f;
  expect_rows(m->forward(three_frames()), torch::tensor({(2.0f / 3) / n, 2.0f / n}).view({1, 2}));
}

TEST(SequenceDescriptor, SeqNetIsAConvolutionMeanedOverTime) {
  // W[:, :, 0] = I, W[:, :, 1] = [[0, 1], [1, 0]], b = (1, 1), w = 2 over L = 3: two outputs,
  // W0 x0 + W1 x1 + b = (2, 3) and W0 x1 + W1 x2 + b = (6, 1); their mean (4, 2) -> (2, 1) / sqrt(5).
  SequenceDescriptor m(ModelKind::kSeqNet, 2, 2, 2, 3);
  {
    const torch::NoGradGuard no_grad;
    m->conv()->weight.copy_(torch::tensor({1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f, 0.0f}).view({2, 2, 2}));
    m->conv()->bias.fill_(1.0f);
  }
  const float s = std::sqrt(5.0f);
  expect_rows(m->forward(three_frames()), torch::tensor({2.0f / s, 1.0f / s}).view({1, 2}));
  // The release's nn.Conv1d names and shapes.
  const auto params = m->named_parameters();
  ASSERT_TRUE(params.contains("conv.weight"));
  EXPECT_EQ(params["conv.weight"].sizes(), (torch::IntArrayRef{2, 2, 2}));
  EXPECT_EQ(params["conv.bias"].sizes(), (torch::IntArrayRef{2}));
}

TEST(SequenceDescriptor, SeqNetNeedsWindowsAsLongAsItsKernel) {
  SequenceDescriptor m(ModelKind::kSeqNet, 2, 2, 3, 3);
  const std::string message = test::error_of([&] { m->forward(torch::ones({1, 2, 2})); });
  EXPECT_NE(message.find("model.kernel_size"), std::string::npos) << message;
}

TEST(SequenceDescriptor, IdentityInitStartsAtAnAverageOfTheFramesAndS1AtTheRawFrames) {
  torch::manual_seed(3);
  ModelOptions o;
  o.kind = ModelKind::kSeqNet;
  o.kernel_size = 3;
  const torch::Tensor windows = torch::randn({4, 5, 6});
  // w = 3 over L = 5: three outputs (x0+x1+x2)/3, (x1+x2+x3)/3, (x2+x3+x4)/3, whose mean weighs
  // the frames (1, 2, 3, 2, 1) / 9.
  SequenceDescriptor s5 = make_sequence_descriptor(o, 6, 5);
  const torch::Tensor triangle = torch::tensor({1.0f, 2.0f, 3.0f, 2.0f, 1.0f}) / 9.0f;
  expect_rows(s5->forward(windows), l2_normalise(torch::einsum("bld,l->bd", {windows, triangle})));
  // w = L: Smoothing.
  o.kernel_size = 5;
  SequenceDescriptor wide = make_sequence_descriptor(o, 6, 5);
  SequenceDescriptor smoothing(ModelKind::kSmoothing, 6, 0, 1, 5);
  expect_rows(wide->forward(windows), smoothing->forward(windows));
  o.kernel_size = 1;
  SequenceDescriptor s1 = make_sequence_descriptor(o, 6, 1);
  EXPECT_TRUE(s1->describes_frames());
  const torch::Tensor frames = torch::randn({7, 6});
  expect_rows(embed_single_frames(s1, frames, torch::kCPU), l2_normalise(frames));
}

TEST(SequenceDescriptor, WindowsAreTheCentredOnesShiftedInward) {
  // Frames 0..5 in two sequences [0, 4) and [4, 6); L = 3. Frames 0 and 3 take the windows
  // shifted inward (0..2 and 1..3); the second sequence is too short: no window, zero rows.
  torch::manual_seed(5);
  const torch::Tensor frames = torch::randn({6, 4});
  const torch::Tensor bounds = torch::tensor({0, 4, 0, 4, 0, 4, 0, 4, 4, 6, 4, 6}, torch::kLong).view({6, 2});
  SequenceDescriptor m(ModelKind::kSmoothing, 4, 0, 1, 3);
  const torch::Tensor out = embed_windows(m, frames, window_starts(bounds, 3), 3, torch::kCPU);
  const torch::Tensor first = l2_normalise(frames.slice(0, 0, 3).mean(0));
  const torch::Tensor second = l2_normalise(frames.slice(0, 1, 4).mean(0));
  expect_rows(out.slice(0, 0, 4), torch::stack({first, first, second, second}));
  expect_rows(out.slice(0, 4, 6), torch::zeros({2, 4}));
}

std::string experiment_error(const std::vector<std::string>& assignments) {
  return test::user_error_message([&] { experiment_from_assignments(assignments, "test"); });
}

TEST(SequenceDescriptor, ModelKeysAreValidatedWithOneLineNamingTheKey) {
  EXPECT_EQ(experiment_error({"model.kind=smoothing"}), "");
  EXPECT_EQ(experiment_error({"model.kind=seqnet", "model.kernel_size=3"}), "");
  EXPECT_EQ(experiment_error({"model.kind=foo"}), "model.kind: expected transform, smoothing, delta, seqnet, cnn or image_model, got 'foo'");
  EXPECT_EQ(experiment_error({"model.kind=delta", "model.out_dim=8"}),
            "model.out_dim: expected 0 for model.kind delta (no parameters: its output has the input's dimension), "
            "got 8");
  EXPECT_EQ(experiment_error({"model.kind=seqnet", "model.kernel_size=0"}),
            "model.kernel_size: expected a temporal width >= 1, got 0");
  EXPECT_EQ(experiment_error({"model.kernel_size=3"}),
            "model.kernel_size: expected 1 for model.kind transform (only seqnet has a temporal kernel), got 3");
  EXPECT_EQ(experiment_error({"model.kind=seqnet", "model.kernel_size=7"}),
            "model.kernel_size: expected at most train.seq_len (5) for model.kind seqnet, got 7");
}

}  // namespace
}  // namespace seqmatchnet
