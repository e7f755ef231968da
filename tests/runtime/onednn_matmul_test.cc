// oneDNN's matmul called directly (runtime/onednn_matmul.h): float32 operands give LibTorch's
// product and, with the epilogue, its unit distances (on every CPU); bf16 operands give the
// float32 product of the bf16-rounded operands, not a bf16-rounded result (where oneDNN has a
// bf16 matmul: AVX-512 CPUs; skipped elsewhere, saying so); its rounding to bf16 is LibTorch's;
// products into reused storage equal fresh ones; and which products go through it at all.

#include "seqmatchnet/runtime/onednn_matmul.h"

#include <limits>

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
  // The distances are those of the rounded rows (match/bf16_distance_operand.h): |a~|^2 + |b~|^2 - 2 a~.b~.
  const torch::Tensor distances = frame_distance_matrix(a, b);
  const torch::Tensor ra = a.to(torch::kBFloat16).to(torch::kFloat64), rb = b.to(torch::kBFloat16).to(torch::kFloat64);
  const torch::Tensor squared = ra.square().sum(1).unsqueeze(1) + rb.square().sum(1).unsqueeze(0) - 2 * torch::matmul(ra, rb.t());
  EXPECT_LT((distances.square().to(torch::kFloat64) - squared).abs().max().item<double>(), 1e-5);
}

TEST(OnednnMatmul, RoundingToBf16IsLibTorchsNearestEven) {
  if (!onednn_bf16_matmul_available()) {
    GTEST_SKIP() << "oneDNN has no bf16 matmul for this CPU (oneDNN 2.6 needs AVX-512); nothing rounds through it";
  }
  // Random values, and ties: 1 + 2^-8 lies halfway between 1 and 1 + 2^-7 (to even: 1), 1 + 3 x 2^-8
  // halfway between 1 + 2^-7 and 1 + 2^-6 (to even: 1 + 2^-6); infinities stay.
  torch::manual_seed(9);
  const torch::Tensor ties = torch::tensor({1.0f + 0x1p-8f, 1.0f + 3 * 0x1p-8f, -(1.0f + 0x1p-8f), 0.0f, -0.0f,
                                            std::numeric_limits<float>::infinity()});
  const torch::Tensor values = torch::cat({torch::randn({5000}) * 100, ties}).reshape({-1, 1}).expand({-1, 3});
  const torch::Tensor got = onednn_round_to_bf16(values);  // a strided view: made contiguous first
  ASSERT_EQ(got.scalar_type(), torch::kBFloat16);
  ASSERT_EQ(got.sizes(), values.sizes());
  EXPECT_TRUE(torch::equal(got.to(torch::kFloat32), values.to(torch::kBFloat16).to(torch::kFloat32)));
  const torch::Tensor tie_results = got.slice(0, 5000).select(1, 0).to(torch::kFloat32);
  EXPECT_EQ(tie_results[0].item<float>(), 1.0f);
  EXPECT_EQ(tie_results[1].item<float>(), 1.0f + 0x1p-6f);
  EXPECT_EQ(tie_results[2].item<float>(), -1.0f);
  EXPECT_EQ(onednn_round_to_bf16(torch::zeros({0, 4})).sizes(), (std::vector<int64_t>{0, 4}));
  EXPECT_THROW(onednn_round_to_bf16(values.to(torch::kFloat64)), std::invalid_argument);
  // Operands rounded once by the caller give the product of float32 ones rounded inside.
  const torch::Tensor a = unit_rows(40, 64, 10), b = unit_rows(30, 64, 11);
  EXPECT_TRUE(torch::equal(onednn_matmul_nt(onednn_round_to_bf16(a), onednn_round_to_bf16(b), OnednnOperands::kBf16),
                           onednn_matmul_nt(a, b, OnednnOperands::kBf16)));
  EXPECT_THROW(onednn_matmul_nt(onednn_round_to_bf16(a), b, OnednnOperands::kFp32), std::invalid_argument);
}

TEST(OnednnMatmul, ProductsIntoReusedStorageEqualFreshOnes) {
  const torch::Tensor a = unit_rows(90, 48, 12), b = unit_rows(70, 48, 13);
  torch::Tensor out = torch::full({90, 70}, 7.0f);
  onednn_matmul_nt_into(a, b, out, OnednnOperands::kFp32, OnednnEpilogue::kUnitDistance);
  EXPECT_TRUE(torch::equal(out, onednn_matmul_nt(a, b, OnednnOperands::kFp32, OnednnEpilogue::kUnitDistance)));
  torch::Tensor wrong = torch::empty({70, 90});
  EXPECT_THROW(onednn_matmul_nt_into(a, b, wrong, OnednnOperands::kFp32), std::invalid_argument);
  torch::Tensor transposed = torch::empty({70, 90}).t();  // the right shape, not contiguous
  EXPECT_THROW(onednn_matmul_nt_into(a, b, transposed, OnednnOperands::kFp32), std::invalid_argument);
  // FrameDistanceBlocks in both precisions: blocks of columns, each equal to frame_distance_matrix
  // of those columns; reused blocks share one storage, fresh ones do not.
  for (const Precision precision : {Precision::kFp32, Precision::kBf16}) {
    const ProductPrecisionScope scope(precision);
    FrameDistanceBlocks blocks(a, b);
    const torch::Tensor whole = blocks.block(0, 70, /*reuse_storage=*/true).clone();
    EXPECT_TRUE(torch::equal(whole, frame_distance_matrix(a, b))) << choice_name(precision);
    const void* storage = blocks.block(0, 70, /*reuse_storage=*/true).data_ptr();
    for (const auto& [begin, end] : {std::pair<int64_t, int64_t>{0, 33}, {33, 70}, {69, 70}}) {
      const torch::Tensor block = blocks.block(begin, end, /*reuse_storage=*/true);
      ASSERT_EQ(block.sizes(), (std::vector<int64_t>{90, end - begin}));
      EXPECT_EQ(block.data_ptr(), storage);
      EXPECT_TRUE(torch::equal(block, frame_distance_matrix(a, b.slice(0, begin, end))))
          << choice_name(precision) << " " << begin;
    }
    // Fresh blocks (the default) are tensors of their own; products of the same shape give the same bits.
    const torch::Tensor fresh = blocks.block(0, 33);
    EXPECT_NE(fresh.data_ptr(), storage);
    EXPECT_TRUE(torch::equal(fresh, frame_distance_matrix(a, b.slice(0, 0, 33)))) << choice_name(precision);
  }
}

TEST(OnednnMatmul, OnlyPlainCpuProductsOutsideAutogradGoThroughIt) {
  const torch::Tensor a = unit_rows(8, 16, 14), b = unit_rows(6, 16, 15);
  {
    const ProductPrecisionScope scope(Precision::kFp32);
    // float32: oneDNN where its AVX-512 kernel is the faster one, LibTorch's elsewhere.
    EXPECT_EQ(onednn_product_operands(a, b).has_value(), onednn_fp32_matmul_preferred());
    EXPECT_FALSE(onednn_product_operands(a.to(torch::kBFloat16), b.to(torch::kBFloat16)).has_value());
    EXPECT_FALSE(onednn_product_operands(a.clone().requires_grad_(), b).has_value());
    EXPECT_FALSE(onednn_product_operands(a.unsqueeze(0), b).has_value());
  }
  const ProductPrecisionScope scope(Precision::kBf16);
  const auto operands = onednn_product_operands(a, b);
  EXPECT_EQ(operands.has_value(), onednn_bf16_matmul_available());
  if (operands) {
    EXPECT_EQ(*operands, OnednnOperands::kBf16);
  }
  EXPECT_FALSE(onednn_product_operands(a.to(torch::kFloat64), b.to(torch::kFloat64)).has_value());
}

}  // namespace onednn_matmul_test
}  // namespace seqmatchnet
