// bf16 distances that are the rounded rows' own (match/bf16_distance_operand.h): the operands'
// layout and rounding, their product -d^2/2, and through frame_distance_matrix under a bf16 scope
// (where oneDNN has a bf16 matmul): a frame lies ~0 from its duplicate, a zero row sqrt(2) from
// everything, and every distance within the operands' own rounding of float32's.

#include "seqmatchnet/match/bf16_distance_operand.h"

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/runtime/precision.h"
#include "tests/support/tensor_helpers.h"

namespace seqmatchnet {
namespace bf16_distance_test {

using test::unit_rows;

// The rounded rows in float64, and their exact Euclidean distances.
torch::Tensor rounded(const torch::Tensor& rows) { return rows.to(torch::kBFloat16).to(torch::kFloat64); }

TEST(Bf16DistanceOperand, RowsAreRoundedAndCarryMinusHalfTheirSquaredNorm) {
  torch::Tensor rows = unit_rows(20, 37, 1);
  rows[3].zero_();
  const torch::Tensor left = bf16_distance_operand(rows, DistanceSide::kLeft);
  const torch::Tensor right = bf16_distance_operand(rows.t().contiguous().t(), DistanceSide::kRight);  // strided
  ASSERT_EQ(left.sizes(), (std::vector<int64_t>{20, 37 + kBf16DistanceExtraColumns}));
  ASSERT_EQ(left.scalar_type(), torch::kBFloat16);
  // The first 37 columns are LibTorch's rounding (nearest, ties to even), on both sides.
  EXPECT_TRUE(torch::equal(left.slice(1, 0, 37), rows.to(torch::kBFloat16)));
  EXPECT_TRUE(torch::equal(right.slice(1, 0, 37), rows.to(torch::kBFloat16)));
  const torch::Tensor l = left.to(torch::kFloat64), r = right.to(torch::kFloat64);
  const torch::Tensor half_squares = -rounded(rows).square().sum(1) / 2;
  // Three bf16 parts hold -|x~|^2/2 to float32's precision; a zero row counts as a unit one.
  const torch::Tensor carried_left = l.slice(1, 37, 40).sum(1), carried_right = r.slice(1, 40, 43).sum(1);
  for (int64_t i = 0; i < 20; ++i) {
    const double expected = i == 3 ? -0.5 : half_squares[i].item<double>();
    EXPECT_NEAR(carried_left[i].item<double>(), expected, 1e-7) << i;
    EXPECT_NEAR(carried_right[i].item<double>(), expected, 1e-7) << i;
  }
  EXPECT_TRUE(torch::equal(l.slice(1, 40, 43), torch::ones({20, 3}, torch::kFloat64)));
  EXPECT_TRUE(torch::equal(r.slice(1, 37, 40), torch::ones({20, 3}, torch::kFloat64)));
  EXPECT_EQ(l.slice(1, 43).abs().sum().item<double>(), 0);
  EXPECT_EQ(r.slice(1, 43).abs().sum().item<double>(), 0);
  // Their product is minus half the squared distance of the rounded rows.
  const torch::Tensor a = rounded(rows);
  const torch::Tensor d2 = (a.unsqueeze(1) - a.unsqueeze(0)).square().sum(-1);
  const torch::Tensor product = torch::matmul(l, r.t());
  for (int64_t i = 0; i < 20; ++i) {
    for (int64_t j = 0; j < 20; ++j) {
      const double expected = i == 3 || j == 3 ? (i == j ? -1.0 : -(1 + a[i == 3 ? j : i].square().sum().item<double>()) / 2)
                                               : -d2[i][j].item<double>() / 2;
      EXPECT_NEAR(product[i][j].item<double>(), expected, 1e-6) << i << "," << j;
    }
  }
  // The tensor-operation form (CUDA's) gives the same operands: the same rounding, the norms within
  // float32's last bit (summed in another order).
  for (const DistanceSide side : {DistanceSide::kLeft, DistanceSide::kRight}) {
    const torch::Tensor by_ops = bf16_distance_operand_by_tensor_ops(rows, side);
    const torch::Tensor by_pass = side == DistanceSide::kLeft ? left : right;
    ASSERT_EQ(by_ops.sizes(), by_pass.sizes());
    ASSERT_EQ(by_ops.scalar_type(), torch::kBFloat16);
    EXPECT_TRUE(torch::equal(by_ops.slice(1, 0, 37), by_pass.slice(1, 0, 37)));
    EXPECT_LT((by_ops.slice(1, 37).to(torch::kFloat64).sum(1) - by_pass.slice(1, 37).to(torch::kFloat64).sum(1))
                  .abs().max().item<double>(), 1e-7);
  }
  EXPECT_THROW(bf16_distance_operand(rows.to(torch::kFloat64), DistanceSide::kLeft), std::invalid_argument);
  EXPECT_THROW(bf16_distance_operand(rows[0], DistanceSide::kLeft), std::invalid_argument);
}

TEST(Bf16Distance, DuplicatesLieAtZeroAndEveryDistanceWithinItsOperandsRounding) {
  // frame_distance_matrix in bf16 goes through oneDNN (float32 results) where it has a bf16
  // matmul, else through LibTorch's product of the same operands, whose -d^2/2 is rounded to bf16
  // (relative 2^-8 at most: d within 2^-8 of itself more); LibTorch's form is checked on every CPU.
  const double libtorch_rounding = std::ldexp(1.0, -8);
  const double path_rounding = onednn_bf16_matmul_available() ? 0.0 : libtorch_rounding;
  for (const int64_t dim : {8, 4096}) {
    torch::Tensor reference = unit_rows(300, dim, 2), query = torch::cat({unit_rows(100, dim, 3), reference.slice(0, 0, 50)});
    reference[7].zero_();
    query[9].zero_();
    torch::Tensor by_path, fp32;
    {
      const ProductPrecisionScope scope(Precision::kBf16);
      by_path = frame_distance_matrix(reference, query);
    }
    {
      const ProductPrecisionScope scope(Precision::kFp32);
      fp32 = frame_distance_matrix(reference, query);
    }
    const torch::Tensor by_libtorch =
        (-2 * torch::matmul(bf16_distance_operand(reference, DistanceSide::kLeft),
                            bf16_distance_operand(query, DistanceSide::kRight).t())
                  .to(torch::kFloat32))
            .clamp_min(0)
            .sqrt();
    const torch::Tensor ref_error = (rounded(reference) - reference.to(torch::kFloat64)).norm(2, 1);
    const torch::Tensor qry_error = (rounded(query) - query.to(torch::kFloat64)).norm(2, 1);
    const std::vector<std::tuple<torch::Tensor, double, std::string>> forms{
        {by_path, path_rounding, "frame_distance_matrix"}, {by_libtorch, libtorch_rounding, "LibTorch's product"}};
    for (const auto& [bf16, rounding, name] : forms) {
      ASSERT_EQ(bf16.sizes(), fp32.sizes()) << name;
      // A frame and its exact duplicate: 0 up to float32 accumulation (sqrt of ~1e-7), where the
      // unit-norm formula sqrt(2 - 2 a~.b~) gave 0.04-0.09. (Reference row 7 was zeroed after the
      // query copied it.)
      torch::Tensor duplicates = bf16.slice(0, 0, 50).slice(1, 100, 150).diagonal().clone();
      duplicates[7] = 0;
      EXPECT_LT(duplicates.max().item<double>(), 2e-3) << dim << " " << name;
      // Zero rows lie sqrt(1 + |b~|^2) from a rounded row b~, sqrt(2) up to the rounding of its norm
      // (relative 2^-8 a component at most: 0.003), and sqrt(2) from each other, as in float32.
      EXPECT_LT((bf16[7] - std::sqrt(2.0)).abs().max().item<double>(), 3e-3 + 2 * rounding) << dim << " " << name;
      EXPECT_LT((bf16.select(1, 9) - std::sqrt(2.0)).abs().max().item<double>(), 3e-3 + 2 * rounding) << dim << " " << name;
      EXPECT_NEAR(bf16[7][9].item<double>(), std::sqrt(2.0), 1e-6 + 2 * rounding) << dim << " " << name;
      // Elsewhere the distance of the rounded rows differs from float32's by at most their rounding
      // (the triangle inequality: | |a~ - b~| - |a - b| | <= |a~ - a| + |b~ - b|), plus accumulation.
      const torch::Tensor bound =
          ref_error.unsqueeze(1) + qry_error.unsqueeze(0) + 2e-3 + rounding * fp32.to(torch::kFloat64);
      torch::Tensor excess = (bf16 - fp32).abs().to(torch::kFloat64) - bound;
      excess.select(0, 7).zero_();
      excess.select(1, 9).zero_();
      EXPECT_LE(excess.max().item<double>(), 0) << dim << " " << name;
      EXPECT_FALSE(torch::isnan(bf16).any().item<bool>()) << name;
    }
  }
}

}  // namespace bf16_distance_test
}  // namespace seqmatchnet
