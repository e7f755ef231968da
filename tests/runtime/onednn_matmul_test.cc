// oneDNN's matmul called directly (runtime/onednn_matmul.h): float32 operands give LibTorch's
// product and, with the epilogue, its unit distances (on every CPU); bf16 operands give the
// float32 product of the bf16-rounded operands, not a bf16-rounded result (where oneDNN has a
// bf16 matmul: AVX-512 CPUs; skipped elsewhere, saying so).

#include "seqmatchnet/runtime/onednn_matmul.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {
namespace onednn_matmul_test {

torch::Tensor unit_rows(int64_t n, int64_t d, uint64_t seed) {
  torch::manual_seed(seed);
  return torch::nn::functional::normalize(torch::randn({n, d}), torch::nn::functional::NormalizeFuncOptions().dim(1));
}

TEST(OnednnMatmul, Float32OperandsGiveLibTorchsProductAndItsUnitDistances) {
  const torch::Tensor a = unit_rows(70, 33, 1), b = unit_rows(50, 33, 2);
  const torch::Tensor expected = torch::matmul(a, b.t());
  const torch::Tensor got = onednn_matmul_nt(a, b, OnednnOperands::kFp32);
  ASSERT_EQ(got.sizes(), expected.sizes());
  EXPECT_EQ(got.scalar_type(), torch::kFloat32);
  EXPECT_LT((got - expected).abs().max().item<double>(), 1e-5);
  // A strided view (every other row, a transposed copy) is made contiguous first.
  const torch::Tensor strided = a.slice(0, 0, 70, 2);
  EXPECT_LT((onednn_matmul_nt(strided, b.t().contiguous().t(), OnednnOperands::kFp32) - torch::matmul(strided, b.t()))
                .abs().max().item<double>(), 1e-5);
  // The epilogue: sqrt(max(0, 2 - 2 dot)); a row against itself is 0 (dot can exceed 1 by rounding).
  const torch::Tensor with_self = torch::cat({b.slice(0, 0, 5), a.slice(0, 0, 5)});
  const torch::Tensor distances = onednn_matmul_nt(a, with_self, OnednnOperands::kFp32, OnednnEpilogue::kUnitDistance);
  // Compared squared: near 0 the square root turns a rounding of 1e-7 into 3e-4.
  const torch::Tensor reference = unit_distance_from_dot(torch::matmul(a, with_self.t()));
  EXPECT_LT((distances.square() - reference.square()).abs().max().item<double>(), 1e-5);
  for (int64_t i = 0; i < 5; ++i) EXPECT_LT(distances[i][5 + i].item<double>(), 1e-3) << i;
  EXPECT_FALSE(torch::isnan(distances).any().item<bool>());
  // Empty sides, and an empty reduction (the product of nothing is 0).
  EXPECT_EQ(onednn_matmul_nt(a.slice(0, 0, 0), b, OnednnOperands::kFp32).sizes(), (std::vector<int64_t>{0, 50}));
  EXPECT_EQ(onednn_matmul_nt(torch::zeros({3, 0}), torch::zeros({2, 0}), OnednnOperands::kFp32).abs().sum().item<double>(), 0);
  EXPECT_THROW(onednn_matmul_nt(a, unit_rows(4, 32, 3), OnednnOperands::kFp32), std::invalid_argument);
  EXPECT_THROW(onednn_matmul_nt(a.to(torch::kFloat64), b, OnednnOperands::kFp32), std::invalid_argument);
}

TEST(OnednnMatmul, Bf16OperandsGiveTheFloat32ProductOfTheRoundedOperands) {
  if (!onednn_bf16_matmul_available()) {
    GTEST_SKIP() << "oneDNN has no bf16 matmul for this CPU (oneDNN 2.6 needs AVX-512); bf16 products use LibTorch's";
  }
  const torch::Tensor a = unit_rows(300, 4096, 4), b = torch::cat({unit_rows(200, 4096, 5), a.slice(0, 0, 20)});
  const torch::Tensor rounded = torch::matmul(a.to(torch::kBFloat16).to(torch::kFloat32),
                                              b.to(torch::kBFloat16).to(torch::kFloat32).t());
  const torch::Tensor got = onednn_matmul_nt(a, b, OnednnOperands::kBf16);
  EXPECT_EQ(got.scalar_type(), torch::kFloat32);
  // Float32 accumulation of the same bf16 operands: equal up to summation order.
  EXPECT_LT((got - rounded).abs().max().item<double>(), 1e-5);
  // (The check above is the one that tells a float32 result from a bf16-rounded one; these bound
  // the operands' rounding.)
  const torch::Tensor exact = torch::matmul(a, b.t());
  EXPECT_LT((got - exact).abs().max().item<double>(), 1e-3);
  const torch::Tensor self = got.slice(1, 200, 220).diagonal();
  EXPECT_LT((self - 1).abs().max().item<double>(), 1e-3);
  // Through product() and frame_distance_matrix() under a bf16 scope.
  const ProductPrecisionScope scope(Precision::kBf16);
  EXPECT_TRUE(bf16_product_keeps_float32());
  EXPECT_LT((product(a, b.t()) - got).abs().max().item<double>(), 1e-6);
  const torch::Tensor distances = frame_distance_matrix(a, b);
  // 1e-4: with post-ops oneDNN may block the accumulation differently from the plain product.
  EXPECT_LT((distances.square() - unit_distance_from_dot(got).square()).abs().max().item<double>(), 1e-4);
}

}  // namespace onednn_matmul_test
}  // namespace seqmatchnet
