// The built-in CNN under bf16 products (train.precision / eval.precision bf16): its convolutions
// and head run through autocast, and what it gives stays what fp32 gives within bf16's rounding:
// float32 unit rows close to fp32's for every pooling, float32 gradients pointing fp32's way, and
// parameters that stay float32. A TorchScript backbone (model.kind image_model) runs under
// autocast the same way.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <vector>

#include "seqmatchnet/model/backbone_encoder.h"
#include "seqmatchnet/model/cnn_encoder.h"
#include "seqmatchnet/runtime/precision.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace image_model_bf16_test {

using test::random_pixels;

struct Pass {
  torch::Tensor embedding;            // [K, D]
  std::vector<torch::Tensor> grads;   // of every parameter, for the loss below
};

Pass forward_backward(FrameEncoder cnn, const torch::Tensor& pixels, Precision precision) {
  const ProductPrecisionScope scope(precision);
  cnn->zero_grad();
  Pass p;
  p.embedding = cnn->forward(pixels);
  // A loss that every output dimension feeds: distances of consecutive frames' embeddings.
  (p.embedding.narrow(0, 1, p.embedding.size(0) - 1) - p.embedding.narrow(0, 0, p.embedding.size(0) - 1))
      .square()
      .sum()
      .backward();
  for (const torch::Tensor& t : cnn->parameters()) p.grads.push_back(t.grad().clone());
  return p;
}

double cosine(const torch::Tensor& a, const torch::Tensor& b) {
  return (a.flatten() * b.flatten()).sum().item<double>() / (a.norm().item<double>() * b.norm().item<double>() + 1e-30);
}

TEST(CnnBf16, EveryPoolingGivesFloat32UnitRowsCloseToFp32sAndGradientsAlongFp32s) {
  for (CnnPooling pooling : {CnnPooling::kFlatten, CnnPooling::kGem, CnnPooling::kNetVlad}) {
    for (int64_t head : {0, 16}) {
      CnnOptions o;
      o.channels = {8, 16, 16};
      o.pooling = pooling;
      o.clusters = 4;
      torch::manual_seed(7);
      CnnEncoder cnn(o, 16, 32, head);
      const torch::Tensor pixels = random_pixels(12, 16, 32, 1, 3);
      const Pass fp32 = forward_backward(cnn, pixels, Precision::kFp32);
      const Pass bf16 = forward_backward(cnn, pixels, Precision::kBf16);
      const std::string what = choice_name(pooling) + (head ? " + head" : "");
      EXPECT_EQ(bf16.embedding.scalar_type(), torch::kFloat32) << what;
      EXPECT_TRUE(torch::allclose(bf16.embedding.norm(2, 1), torch::ones({12}), 1e-5, 1e-6)) << what;
      // bf16 keeps 8 bits of mantissa: each layer's products move by ~2^-9 relative.
      const double worst = (bf16.embedding - fp32.embedding).abs().max().item<double>();
      EXPECT_LT(worst, 0.01) << what;  // 0.004 the most seen
      EXPECT_GT(worst, 0) << what << ": the bf16 pass computed exactly fp32's (autocast never ran?)";
      ASSERT_EQ(bf16.grads.size(), fp32.grads.size());
      for (size_t i = 0; i < bf16.grads.size(); ++i) {
        EXPECT_EQ(bf16.grads[i].scalar_type(), torch::kFloat32) << what << " parameter " << i;
        EXPECT_GT(cosine(bf16.grads[i], fp32.grads[i]), 0.95) << what << " parameter " << i;  // 0.97 the least seen
      }
      for (const torch::Tensor& t : cnn->parameters()) EXPECT_EQ(t.scalar_type(), torch::kFloat32) << what;
    }
  }
}

TEST(CnnBf16, WithoutAGradientTheEmbeddingIsTheSame) {
  torch::manual_seed(8);
  CnnEncoder cnn(CnnOptions{}, 32, 64, 0);
  const torch::Tensor pixels = random_pixels(5, 32, 64, 1, 4);
  const ProductPrecisionScope bf16(Precision::kBf16);
  const torch::Tensor with_grad = cnn->forward(pixels).detach();
  const torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(cnn->forward(pixels), with_grad));
}

// The batch-norm backbone of tests/python/make_image_model.py, in training mode, with a head.
struct Bf16Backbone : test::TempFolderTest {
  Bf16Backbone() : TempFolderTest("bf16_backbone_") {}
  bool make_models() { return test::write_python_image_models(dir()); }
};

TEST_F(Bf16Backbone, ATorchScriptBackboneRunsUnderAutocastAndStaysCloseToFp32) {
  if (!make_models()) GTEST_SKIP() << "needs Debian's python3-torch to write the TorchScript backbones";
  const torch::Tensor frames = random_pixels(6, 8, 16, 3, 3);
  BackboneOptions o;
  o.head = ImageHead::kLinear;
  o.out_dim = 6;
  BackboneEncoder b(read_backbone_file(path("bn.pt")), "bn.pt", o, frames.slice(0, 0, 1));
  b->train();
  const Pass fp32 = forward_backward(b, frames, Precision::kFp32);
  const Pass bf16 = forward_backward(b, frames, Precision::kBf16);
  EXPECT_EQ(bf16.embedding.scalar_type(), torch::kFloat32);
  const double worst = (bf16.embedding - fp32.embedding).abs().max().item<double>();
  EXPECT_GT(worst, 0);
  EXPECT_LT(worst, 0.02);
  double largest = 0;
  for (const torch::Tensor& g : fp32.grads) largest = std::max(largest, g.norm().item<double>());
  for (size_t i = 0; i < bf16.grads.size(); ++i) {
    EXPECT_EQ(bf16.grads[i].scalar_type(), torch::kFloat32) << i;
    // conv1's bias feeds batch norm, which takes the mean out: its gradient is zero up to rounding.
    if (fp32.grads[i].norm().item<double>() < 1e-4 * largest) continue;
    EXPECT_GT(cosine(bf16.grads[i], fp32.grads[i]), 0.95) << i;
  }
}

// A backbone that flattens with .view(B, -1) cannot take channels-last maps: its constructor's
// probe finds that out, and its bf16 passes get NCHW maps (autocast still on).
TEST_F(Bf16Backbone, ABackboneThatRefusesChannelsLastTrainsInBf16OnNchwMaps) {
  if (!make_models()) GTEST_SKIP() << "needs Debian's python3-torch to write the TorchScript backbones";
  const torch::Tensor frames = random_pixels(4, 8, 16, 3, 4);
  BackboneEncoder b(read_backbone_file(path("view.pt")), "view.pt", BackboneOptions{}, frames.slice(0, 0, 1));
  EXPECT_EQ(b->backbone_dim(), 4 * 4 * 8);
  b->train();
  const Pass fp32 = forward_backward(b, frames, Precision::kFp32);
  const Pass bf16 = forward_backward(b, frames, Precision::kBf16);
  const double worst = (bf16.embedding - fp32.embedding).abs().max().item<double>();
  EXPECT_GT(worst, 0);
  EXPECT_LT(worst, 0.02);
}

}  // namespace image_model_bf16_test
}  // namespace seqmatchnet
