// LibTorch's autocast as the image models use it: on only under bf16 products (or when asked),
// convolutions and linear layers in bf16 inside, float32 after; scopes nest and restore what they
// found, an exception included; the weights' bf16 copies are dropped with the outermost scope, so a weight changed in
// place (an optimiser step) is seen by the next forward.

#include "seqmatchnet/runtime/bf16_autocast.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <ATen/autocast_mode.h>

#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {
namespace bf16_autocast_test {

torch::Tensor conv(const torch::Tensor& x, const torch::Tensor& w) { return torch::conv2d(x, w); }

TEST(Bf16Autocast, ConvolutionsRunInBf16InsideAndFloat32OutsideAndNestedScopesRestoreTheState) {
  torch::manual_seed(1);
  const torch::Tensor x = torch::randn({2, 3, 8, 8}), w = torch::randn({4, 3, 3, 3});
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  {
    const Bf16Autocast on(c10::DeviceType::CPU, true);
    EXPECT_TRUE(on.on());
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    EXPECT_EQ(conv(x, w).scalar_type(), torch::kBFloat16);
    EXPECT_EQ(torch::nn::functional::linear(x.flatten(1), torch::randn({5, 192})).scalar_type(), torch::kBFloat16);
    {
      const Bf16Autocast inner(c10::DeviceType::CPU, true);
      EXPECT_EQ(conv(x, w).scalar_type(), torch::kBFloat16);
    }
    EXPECT_TRUE(at::autocast::is_cpu_enabled());  // the inner scope left the outer one's state
    {
      const Bf16Autocast off(c10::DeviceType::CPU, false);  // a no-op: it does not switch autocast off
      EXPECT_FALSE(off.on());
      EXPECT_TRUE(at::autocast::is_cpu_enabled());
    }
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_EQ(conv(x, w).scalar_type(), torch::kFloat32);
  {
    const Bf16Autocast off(c10::DeviceType::CPU, false);
    EXPECT_EQ(conv(x, w).scalar_type(), torch::kFloat32);
  }
}

// A forward pass that throws (a user's model raising) leaves autocast as it found it.
TEST(Bf16Autocast, AnExceptionInsideTheScopeLeavesAutocastOff) {
  try {
    const Bf16Autocast autocast(c10::DeviceType::CPU, true);
    torch::conv2d(torch::zeros({1, 3, 4, 4}), torch::zeros({2, 5, 3, 3}));  // channels do not match
    FAIL() << "expected the convolution to throw";
  } catch (const c10::Error&) {
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_EQ(torch::conv2d(torch::zeros({1, 3, 4, 4}), torch::zeros({2, 3, 3, 3})).scalar_type(), torch::kFloat32);
}

TEST(Bf16Autocast, FollowsThisThreadsProductPrecision) {
  {
    const ProductPrecisionScope fp32(Precision::kFp32);
    const Bf16Autocast autocast(c10::DeviceType::CPU);
    EXPECT_FALSE(autocast.on());
    EXPECT_FALSE(at::autocast::is_cpu_enabled());
  }
  {
    const ProductPrecisionScope bf16(Precision::kBf16);
    const Bf16Autocast autocast(c10::DeviceType::CPU);
    EXPECT_TRUE(autocast.on());
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    EXPECT_EQ(at::autocast::get_autocast_cpu_dtype(), at::kBFloat16);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
}

// Autocast caches the bf16 copy of a float32 leaf that requires grad (a parameter) while its
// outermost scope lives. A weight updated in place between two forward passes must be cast
// anew: without the cache dropped at the scope's end the second pass would use the old weight.
TEST(Bf16Autocast, AWeightChangedInPlaceBetweenScopesIsSeenByTheNextForward) {
  torch::manual_seed(2);
  torch::nn::Linear layer(8, 4);
  const torch::Tensor x = torch::randn({3, 8});
  torch::Tensor before, after;
  {
    const Bf16Autocast autocast(c10::DeviceType::CPU, true);
    before = layer->forward(x).to(torch::kFloat32);
  }
  {
    const torch::NoGradGuard no_grad;
    layer->weight.mul_(-1);  // as an optimiser step would, in place
  }
  {
    const Bf16Autocast autocast(c10::DeviceType::CPU, true);
    after = layer->forward(x).to(torch::kFloat32);
  }
  const torch::Tensor expected = torch::nn::functional::linear(x, layer->weight, layer->bias);
  EXPECT_LT((after - expected).abs().max().item<double>(), 0.05);
  EXPECT_GT((after - before).abs().max().item<double>(), 0.1);
}

}  // namespace bf16_autocast_test
}  // namespace seqmatchnet
