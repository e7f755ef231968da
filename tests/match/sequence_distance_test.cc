// Eq. 3 (aligned sequence distance), Eq. 4 (conv2d of the distance matrix) and a naive loop agree,
// borders and sequence bounds included.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <limits>

#include "seqmatchnet/bench/tensor_memory.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/match/retrieval.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {
namespace {

torch::Tensor random_unit_rows(int64_t n, int64_t d, int64_t seed) {
  torch::manual_seed(seed);
  return l2_normalise(torch::randn({n, d}));
}

// The definition, frame by frame: mean_t ||r[s_i + t] - q[s_j + t]|| with the release's window
// starts (centred, shifted inward at a bound).
double naive_sequence_distance(const torch::Tensor& r, const torch::Tensor& q, int64_t si, int64_t sj, int64_t L) {
  double sum = 0;
  for (int64_t t = 0; t < L; ++t) {
    double sq = 0;
    for (int64_t k = 0; k < r.size(1); ++k) {
      const double diff = r[si + t][k].item<double>() - q[sj + t][k].item<double>();
      sq += diff * diff;
    }
    sum += std::sqrt(sq);
  }
  return sum / static_cast<double>(L);
}

int64_t naive_start(int64_t i, int64_t begin, int64_t end, int64_t L) {
  return std::max(begin, std::min(i - L / 2, end - L));
}

torch::Tensor one_sequence(int64_t n) { return torch::tensor({int64_t{0}, n}).repeat({n, 1}); }

class SequenceMatrixTest : public ::testing::TestWithParam<int64_t> {};

TEST_P(SequenceMatrixTest, Eq4ConvEqualsEq3AndNaiveLoopIncludingBorders) {
  const int64_t L = GetParam();
  const int64_t n = 23, m = 17, d = 8;
  const torch::Tensor r = random_unit_rows(n, d, 1), q = random_unit_rows(m, d, 2);
  SequenceMatrixOptions small_blocks;
  small_blocks.max_block_elements = n * 7;  // force several column blocks
  small_blocks.aggregation = Aggregation::kConv2d;
  const torch::Tensor eq4 = sequence_distance_matrix(r, q, window_starts(one_sequence(n), L),
                                                     window_starts(one_sequence(m), L), L, small_blocks);
  ASSERT_EQ(eq4.sizes(), (torch::IntArrayRef{n, m}));
  small_blocks.aggregation = Aggregation::kShiftedDiagonal;
  const torch::Tensor diagonal = sequence_distance_matrix(r, q, window_starts(one_sequence(n), L),
                                                          window_starts(one_sequence(m), L), L, small_blocks);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = 0; j < m; ++j) {
      const int64_t si = naive_start(i, 0, n, L), sj = naive_start(j, 0, m, L);
      const double naive = naive_sequence_distance(r, q, si, sj, L);
      const torch::Tensor a = r.slice(0, si, si + L), b = q.slice(0, sj, sj + L);
      const double eq3 = sequence_distance(a, b).item<double>();
      EXPECT_NEAR(eq4[i][j].item<double>(), naive, 1e-5) << "i=" << i << " j=" << j;
      EXPECT_NEAR(diagonal[i][j].item<double>(), naive, 1e-5) << "i=" << i << " j=" << j;
      EXPECT_NEAR(eq3, naive, 1e-5) << "i=" << i << " j=" << j;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SeqLens, SequenceMatrixTest, ::testing::Values(1, 2, 4, 5));

TEST(SequenceMatrix, ConvAggregateIsMeanOfDiagonals) {
  const torch::Tensor dist = torch::arange(30, torch::kFloat32).view({5, 6});
  const torch::Tensor v = conv2d_identity_aggregate(dist, 3);
  ASSERT_EQ(v.sizes(), (torch::IntArrayRef{3, 4}));
  // out[a, b] = (D[a,b] + D[a+1,b+1] + D[a+2,b+2]) / 3 = D[a,b] + 7 on this matrix.
  EXPECT_TRUE(torch::allclose(v, dist.slice(0, 0, 3).slice(1, 0, 4) + 7.0));
  EXPECT_TRUE(torch::allclose(shifted_diagonal_aggregate(dist, 3), v));
}

TEST(SequenceMatrix, BoundsKeepWindowsInsideTheirSequenceAndShortSequencesGetInfinity) {
  const int64_t L = 3, n = 12, m = 9, d = 6;
  const torch::Tensor r = random_unit_rows(n, d, 3), q = random_unit_rows(m, d, 4);
  // Reference: sequences [0,5), [5,7) (shorter than L: no window), [7,12). Query: [0,4), [4,9).
  torch::Tensor rb = torch::empty({n, 2}, torch::kInt64), qb = torch::empty({m, 2}, torch::kInt64);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t b = i < 5 ? 0 : i < 7 ? 5 : 7, e = i < 5 ? 5 : i < 7 ? 7 : 12;
    rb[i][0] = b;
    rb[i][1] = e;
  }
  for (int64_t j = 0; j < m; ++j) {
    qb[j][0] = j < 4 ? 0 : 4;
    qb[j][1] = j < 4 ? 4 : 9;
  }
  const torch::Tensor eq4 = sequence_distance_matrix(r, q, window_starts(rb, L), window_starts(qb, L), L);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = 0; j < m; ++j) {
      if (i == 5 || i == 6) {
        EXPECT_TRUE(std::isinf(eq4[i][j].item<float>()));
        continue;
      }
      const int64_t si = naive_start(i, rb[i][0].item<int64_t>(), rb[i][1].item<int64_t>(), L);
      const int64_t sj = naive_start(j, qb[j][0].item<int64_t>(), qb[j][1].item<int64_t>(), L);
      EXPECT_NEAR(eq4[i][j].item<double>(), naive_sequence_distance(r, q, si, sj, L), 1e-5) << i << "," << j;
    }
  }
}

// The CPU computes the shifted diagonal sums, the gather and the +inf in one pass per block;
// it must give exactly the numbers of the tensor operations it replaces (which other devices
// still run), borders, bounds and frames without a window included. Exactly: on one block, where
// both sum the same products (a product of another shape may round differently); several
// blocks are compared within float rounding.
TEST(SequenceMatrix, OnePassCpuAggregationIsBitwiseTheTensorOperations) {
  const int64_t n = 31, m = 26, d = 12;
  const torch::Tensor r = random_unit_rows(n, d, 7), q = random_unit_rows(m, d, 8);
  // Reference: [0, 12), [12, 14) (too short for L >= 3), [14, 31). Query: [0, 9), [9, 26).
  torch::Tensor rb = torch::empty({n, 2}, torch::kInt64), qb = torch::empty({m, 2}, torch::kInt64);
  for (int64_t i = 0; i < n; ++i) {
    rb[i][0] = i < 12 ? 0 : i < 14 ? 12 : 14;
    rb[i][1] = i < 12 ? 12 : i < 14 ? 14 : 31;
  }
  for (int64_t j = 0; j < m; ++j) {
    qb[j][0] = j < 9 ? 0 : 9;
    qb[j][1] = j < 9 ? 9 : 26;
  }
  for (const int64_t L : {1, 3, 5}) {
    const torch::Tensor rs = window_starts(rb, L), qs = window_starts(qb, L);
    const torch::Tensor fast = sequence_distance_matrix(r, q, rs, qs, L);  // one block of 26 columns
    SequenceMatrixOptions blocks;
    blocks.max_block_elements = n * 9;  // several column blocks, one spanning the query bound
    const torch::Tensor blocked = sequence_distance_matrix(r, q, rs, qs, L, blocks);
    EXPECT_TRUE(torch::allclose(blocked, fast, 1e-6, 1e-6)) << "L=" << L;
    EXPECT_TRUE(torch::equal(torch::isinf(blocked), torch::isinf(fast))) << "L=" << L;
    // The tensor-operation form, on the whole matrix at once.
    const torch::Tensor valid = shifted_diagonal_aggregate(frame_distance_matrix(r, q), L);
    torch::Tensor expected = valid.index({rs.clamp(0, n - L).unsqueeze(1), qs.clamp(0, m - L).unsqueeze(0)});
    expected.masked_fill_((rs < 0).unsqueeze(1), std::numeric_limits<float>::infinity());
    expected.masked_fill_((qs < 0).unsqueeze(0), std::numeric_limits<float>::infinity());
    EXPECT_TRUE(torch::equal(fast, expected)) << "L=" << L << ", largest difference "
                                              << (fast - expected).abs().nan_to_num(0).max().item<float>();
    EXPECT_EQ(torch::isinf(fast).sum().item<int64_t>(), torch::isinf(expected).sum().item<int64_t>()) << "L=" << L;
  }
}

TEST(SequenceMatrix, ColumnSubsetEqualsFullMatrixColumns) {
  const int64_t L = 5, n = 40, m = 30;
  const torch::Tensor r = random_unit_rows(n, 16, 5), q = random_unit_rows(m, 16, 6);
  const torch::Tensor rs = window_starts(one_sequence(n), L), qs = window_starts(one_sequence(m), L);
  const torch::Tensor full = sequence_distance_matrix(r, q, rs, qs, L);
  const torch::Tensor cols = torch::tensor(std::vector<int64_t>{29, 0, 13, 14, 13, 7});
  const torch::Tensor subset = sequence_distance_columns(r, q, rs, qs.index_select(0, cols), L);
  EXPECT_TRUE(torch::allclose(subset, full.index_select(1, cols), 1e-5, 1e-6));
}

// Mining may aggregate by conv2d (match.aggregation: conv2d): the same columns, with sequence
// bounds (windows shifted inward, reference frames without a window at +inf).
TEST(SequenceMatrix, ColumnSubsetByConv2dEqualsShiftedSums) {
  const int64_t L = 4, n = 37, m = 23;
  const torch::Tensor r = random_unit_rows(n, 8, 15), q = random_unit_rows(m, 8, 16);
  torch::Tensor rb = torch::empty({n, 2}, torch::kLong);
  for (int64_t i = 0; i < n; ++i) {  // sequences [0, 20), [20, 22) (too short: no window), [22, 37)
    rb[i][0] = i < 20 ? 0 : i < 22 ? 20 : 22;
    rb[i][1] = i < 20 ? 20 : i < 22 ? 22 : 37;
  }
  const torch::Tensor rs = window_starts(rb, L), qs = window_starts(one_sequence(m), L);
  const torch::Tensor cols = qs.index_select(0, torch::tensor(std::vector<int64_t>{0, 22, 11, 11, 3}));
  const torch::Tensor shifted = sequence_distance_columns(r, q, rs, cols, L, Aggregation::kShiftedDiagonal);
  const torch::Tensor conv = sequence_distance_columns(r, q, rs, cols, L, Aggregation::kConv2d);
  ASSERT_EQ(conv.sizes(), shifted.sizes());
  EXPECT_TRUE(std::isinf(conv[20][0].item<float>()));
  EXPECT_TRUE(torch::equal(torch::isinf(conv), torch::isinf(shifted)));
  const torch::Tensor finite = ~torch::isinf(shifted);
  EXPECT_TRUE(torch::allclose(conv.masked_select(finite), shifted.masked_select(finite), 1e-5, 1e-6));
  SequenceMatrixOptions by_conv;
  by_conv.aggregation = Aggregation::kConv2d;
  const torch::Tensor full = sequence_distance_matrix(r, q, rs, qs, L, by_conv);
  EXPECT_TRUE(torch::allclose(conv.masked_select(finite),
                              full.index_select(1, torch::tensor(std::vector<int64_t>{0, 22, 11, 11, 3})).masked_select(finite),
                              1e-5, 1e-6));
}

// Issue 4's memory target: the blocked computation holds its output plus one block of columns
// and the block's temporaries, far from a second N x M matrix.
TEST(SequenceMatrix, PeakTensorMemoryStaysWithinOneAndAHalfOutputs) {
  track_tensor_memory();
  const int64_t n = 2000, m = 1500, L = 5;
  const torch::Tensor r = random_unit_rows(n, 16, 11), q = random_unit_rows(m, 16, 12);
  const torch::Tensor rs = window_starts(single_sequence_bounds(n), L), qs = window_starts(single_sequence_bounds(m), L);
  SequenceMatrixOptions o;
  o.max_block_elements = n * 100;  // 15 blocks, as a 15000 x 15000 matrix has ~14 at the default
  const size_t before = tensor_bytes_now();
  reset_tensor_peak();
  const torch::Tensor out = sequence_distance_matrix(r, q, rs, qs, L, o);
  const double output_bytes = 4.0 * n * m;
  const double ratio = static_cast<double>(tensor_bytes_peak() - before) / output_bytes;
  EXPECT_GE(ratio, 1.0);
  EXPECT_LE(ratio, 1.5);
  // The default options, with the same numbers.
  const torch::Tensor held = out.clone();
  const torch::Tensor by_default = sequence_distance_matrix(r, q, rs, qs, L);
  EXPECT_TRUE(torch::allclose(held, by_default, 1e-6, 1e-6));
  // They keep the bound too once the output is more than a few blocks of kQueryRowBlock columns
  // (match/retrieval.h: the default blocks do not depend on M).
  const int64_t wide = 6 * kQueryRowBlock;
  const torch::Tensor qw = random_unit_rows(wide, 16, 13);
  const torch::Tensor qws = window_starts(single_sequence_bounds(wide), L);
  const size_t before_default = tensor_bytes_now();
  reset_tensor_peak();
  const torch::Tensor wide_out = sequence_distance_matrix(r, qw, rs, qws, L);
  EXPECT_LE(static_cast<double>(tensor_bytes_peak() - before_default) / (4.0 * n * wide), 1.5);
}

TEST(FrameDistance, IdenticalAndZeroRowsGiveNoNaN) {
  torch::Tensor x = random_unit_rows(4, 8, 7);
  x[2].zero_();
  const torch::Tensor dist = frame_distance_matrix(x, x);
  EXPECT_FALSE(dist.isnan().any().item<bool>());
  EXPECT_NEAR(dist[0][0].item<double>(), 0.0, 1e-3);
  EXPECT_NEAR(dist[2][1].item<double>(), std::sqrt(2.0), 1e-6);
}

TEST(Windows, CentredShiftedInwardAndFits) {
  const torch::Tensor starts = window_starts(one_sequence(10), 4);
  // i - 2 clamped to [0, 6].
  const std::vector<int64_t> expected = {0, 0, 0, 1, 2, 3, 4, 5, 6, 6};
  for (int64_t i = 0; i < 10; ++i) EXPECT_EQ(starts[i].item<int64_t>(), expected[static_cast<size_t>(i)]);
  const torch::Tensor fits = centred_window_fits(one_sequence(10), 4);
  for (int64_t i = 0; i < 10; ++i) EXPECT_EQ(fits[i].item<bool>(), i >= 2 && i <= 8) << i;
}

}  // namespace
}  // namespace seqmatchnet
