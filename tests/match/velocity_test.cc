// Velocity-tolerant sequence matching (match/velocity.h): a slope-2 path is found with [1, 2]
// and not with [1]; [1.0] is today's Eq. 4 bit for bit in every mode; the matrix equals its
// loop definition with bounds; online equals offline; the shortlist covering every frame equals
// exhaustive; bad velocity lists are rejected by name.

#include "seqmatchnet/match/velocity.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <vector>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/match/retriever.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace velocity_test {

using test::bounds_of;
using test::unit_rows;

constexpr int64_t L = 5;
const float kInf = std::numeric_limits<float>::infinity();

TEST(SlopeWindow, RoundsHalfAwayFromZeroFromTheWindowsFirstFrame) {
  EXPECT_EQ(slope_window(1.0, L).offsets, (std::vector<int64_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(slope_window(1.0, L).identity());
  EXPECT_EQ(slope_window(1.5, L).offsets, (std::vector<int64_t>{0, 2, 3, 5, 6}));  // 1.5 -> 2, 4.5 -> 5
  EXPECT_EQ(slope_window(1.5, L).span, 7);
  EXPECT_EQ(slope_window(1.5, L).lead, 3);
  EXPECT_EQ(slope_window(0.5, L).offsets, (std::vector<int64_t>{0, 1, 1, 2, 2}));  // 0.5 -> 1, 1.5 -> 2
  EXPECT_EQ(slope_window(2.0, L).lead, 4);
  // 1.05 rounds to the identity: it shares [1.0]'s window.
  EXPECT_TRUE(slope_window(1.05, L).identity());
  EXPECT_EQ(slope_windows({1.0, 1.05, 2.0, 2.0}, L).size(), 2u);
}

TEST(SlopeWindow, StartsShiftInwardAtBoundsAndMissWhereTheSpanDoesNotFit) {
  // Sequences of 12 and 6 frames; v = 2 spans 9 frames, lead 4.
  const torch::Tensor starts = slope_window_starts(bounds_of({12, 6}), slope_window(2.0, L));
  const std::vector<int64_t> expected = {0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, -1, -1, -1, -1, -1, -1};
  EXPECT_EQ(std::vector<int64_t>(starts.data_ptr<int64_t>(), starts.data_ptr<int64_t>() + starts.numel()), expected);
  EXPECT_TRUE(torch::equal(slope_window_starts(bounds_of({12, 6, 3}), slope_window(1.0, L)),
                           window_starts(bounds_of({12, 6, 3}), L)));
}

// Reference frames are basis vectors e_r; query frame q is e_{2q + 3}: the frame distance is 0
// on the path r = 2q + 3 (the query drives twice as fast) and sqrt(2) everywhere else.
struct SlopeTwoRoute {
  static constexpr int64_t n = 60, m = 25;
  torch::Tensor reference = torch::eye(n);
  torch::Tensor query = [] {
    torch::Tensor q = torch::zeros({m, n});
    for (int64_t j = 0; j < m; ++j) q[j][2 * j + 3] = 1;
    return q;
  }();
  torch::Tensor reference_bounds = bounds_of({n});
  torch::Tensor query_starts = window_starts(bounds_of({m}), L);
};

TEST(VelocityDistanceMatrix, FindsTheSlopeTwoPathWithOneAndTwoButNotWithOneAlone) {
  const SlopeTwoRoute route;
  for (Aggregation aggregation : {Aggregation::kShiftedDiagonal, Aggregation::kConv2d}) {
    SequenceMatrixOptions options;
    options.aggregation = aggregation;
    const torch::Tensor with_two = velocity_distance_matrix(route.reference, route.query, route.reference_bounds,
                                                            route.query_starts, L, {1.0, 2.0}, options);
    const torch::Tensor diagonal = velocity_distance_matrix(route.reference, route.query, route.reference_bounds,
                                                            route.query_starts, L, {1.0}, options);
    for (int64_t j = 2; j < SlopeTwoRoute::m - 2; ++j) {  // queries whose centred window is not shifted
      const auto [best, where] = with_two.select(1, j).min(0);
      EXPECT_EQ(where.item<int64_t>(), 2 * j + 3) << "query " << j;
      EXPECT_NEAR(best.item<float>(), 0.0F, 1e-6) << "query " << j;
      // The diagonal meets the path at one frame at most: 4 of 5 frames at sqrt(2).
      EXPECT_NEAR(diagonal.select(1, j).min().item<float>(), 4 * std::sqrt(2.0F) / 5, 1e-5) << "query " << j;
    }
  }
}

// The loop definition of the velocity matrix: for each velocity that fits reference frame i's
// sequence, the window start clamp(i - lead, start, end - span) and frames start + round(v t).
float naive_entry(const torch::Tensor& ref, const torch::Tensor& qry, const torch::Tensor& bounds, int64_t qs,
                  const std::vector<double>& velocities, int64_t i) {
  float best = kInf;
  const int64_t lo = bounds[i][0].item<int64_t>(), hi = bounds[i][1].item<int64_t>();
  for (double v : velocities) {
    const int64_t span = std::llround(v * (L - 1)) + 1, lead = std::llround(v * (L / 2));
    if (span > hi - lo) continue;
    const int64_t s = std::clamp(i - lead, lo, hi - span);
    double sum = 0;
    for (int64_t t = 0; t < L; ++t) sum += (ref[s + std::llround(v * t)] - qry[qs + t]).norm().item<double>();
    best = std::min(best, static_cast<float>(sum / L));
  }
  return best;
}

TEST(VelocityDistanceMatrix, EqualsItsLoopDefinitionWithBoundsInBothAggregations) {
  const torch::Tensor ref = unit_rows(50, 6, 1), qry = unit_rows(20, 6, 2);
  const torch::Tensor ref_bounds = bounds_of({22, 6, 4, 18});  // 6 fits v <= 1.25, 4 fits v < 1
  const torch::Tensor q_starts = window_starts(bounds_of({12, 8}), L);
  // The list, and each slope alone: a single slope on the CPU takes the one-pass aggregation
  // (aggregate_windows_into) with shifted, the tensor path with conv2d.
  for (const std::vector<double>& velocities :
       {std::vector<double>{0.7, 1.0, 1.25, 2.0}, std::vector<double>{0.7}, std::vector<double>{1.25},
        std::vector<double>{2.0}}) {
    for (Aggregation aggregation : {Aggregation::kShiftedDiagonal, Aggregation::kConv2d}) {
      SequenceMatrixOptions options;
      options.aggregation = aggregation;
      options.max_block_elements = 50 * 8;  // several column blocks
      const torch::Tensor got = velocity_distance_matrix(ref, qry, ref_bounds, q_starts, L, velocities, options);
      for (int64_t i = 0; i < 50; ++i) {
        for (int64_t j = 0; j < 20; ++j) {
          const float expected = naive_entry(ref, qry, ref_bounds, q_starts[j].item<int64_t>(), velocities, i);
          const float value = got[i][j].item<float>();
          if (std::isinf(expected)) {
            EXPECT_TRUE(std::isinf(value)) << i << "," << j << " v[0] " << velocities[0];
          } else {
            ASSERT_NEAR(value, expected, 1e-5) << i << "," << j << " v[0] " << velocities[0];
          }
        }
      }
    }
  }
}

TEST(VelocityDistanceMatrix, UnitVelocityIsTodaysEq4BitForBit) {
  const torch::Tensor ref = unit_rows(70, 8, 3), qry = unit_rows(45, 8, 4);
  const torch::Tensor ref_bounds = bounds_of({30, 3, 37}), q_starts = window_starts(bounds_of({20, 25}), L);
  for (Aggregation aggregation : {Aggregation::kShiftedDiagonal, Aggregation::kConv2d}) {
    SequenceMatrixOptions options;
    options.aggregation = aggregation;
    const torch::Tensor today = sequence_distance_matrix(ref, qry, window_starts(ref_bounds, L), q_starts, L, options);
    for (const std::vector<double>& same : {std::vector<double>{1.0}, std::vector<double>{1.0, 1.05}}) {
      EXPECT_TRUE(torch::equal(velocity_distance_matrix(ref, qry, ref_bounds, q_starts, L, same, options), today));
    }
  }
}

TEST(VelocityDistanceColumns, AreTheVelocityMatrixsColumnsInBothAggregations) {
  const torch::Tensor ref = unit_rows(50, 6, 11), qry = unit_rows(30, 6, 12);
  const torch::Tensor ref_bounds = bounds_of({22, 6, 22}), q_starts = window_starts(bounds_of({30}), L);
  const std::vector<double> velocities = {0.8, 1.0, 1.5, 2.0};
  const torch::Tensor full = velocity_distance_matrix(ref, qry, ref_bounds, q_starts, L, velocities);
  const torch::Tensor subset = torch::tensor(std::vector<int64_t>{3, 0, 17, 25});
  for (Aggregation aggregation : {Aggregation::kShiftedDiagonal, Aggregation::kConv2d}) {
    const torch::Tensor columns = velocity_distance_columns(ref, qry, ref_bounds, q_starts.index_select(0, subset), L,
                                                            velocities, aggregation);
    EXPECT_TRUE(torch::allclose(columns, full.index_select(1, subset), 1e-5, 1e-6));
  }
  // [1.0]: sequence_distance_columns itself.
  EXPECT_TRUE(torch::equal(
      velocity_distance_columns(ref, qry, ref_bounds, q_starts.index_select(0, subset), L, {1.0}),
      sequence_distance_columns(ref, qry, window_starts(ref_bounds, L), q_starts.index_select(0, subset), L)));
}

struct Case {
  EmbeddedTraversal reference{unit_rows(60, 12, 5), bounds_of({25, 3, 32})};
  EmbeddedTraversal query{unit_rows(40, 12, 6), bounds_of({18, 22})};
};

RetrieverOptions options(RetrievalMode mode, std::vector<double> velocities) {
  RetrieverOptions o;
  o.mode = mode;
  o.seq_len = L;
  o.velocities = std::move(velocities);
  o.shortlist.k = 100;  // > N = 60: every reference frame is a shortlist candidate
  return o;
}

TEST(VelocityRetriever, UnitVelocityIsTheTopKOfTodaysEq4MatrixAndTheDefault) {
  const Case c;
  const Retrieval eq4 = retrieve_top_k(
      sequence_distance_matrix(c.reference.frames, c.query.frames, window_starts(c.reference.seq_bounds, L),
                               window_starts(c.query.seq_bounds, L), L),
      7);
  const Retrieval unit = make_retriever(options(RetrievalMode::kExhaustive, {1.0}))->retrieve(c.reference, c.query, 7);
  EXPECT_TRUE(torch::equal(unit.indices, eq4.indices));
  EXPECT_TRUE(torch::equal(unit.distances, eq4.distances));
  EXPECT_EQ(RetrieverOptions{}.velocities, std::vector<double>{1.0});
  const auto retriever = make_retriever(options(RetrievalMode::kExhaustive, {1.0, 1.5}));
  retriever->retrieve(c.reference, c.query, 3);
  EXPECT_EQ(retriever->parameters_used()["velocities"], nlohmann::json::array({1.0, 1.5}));
}

TEST(VelocityRetriever, ShortlistCoveringEveryFrameEqualsExhaustive) {
  const Case c;
  const std::vector<double> velocities = {0.8, 1.0, 1.5, 2.0};
  const Retrieval shortlist = make_retriever(options(RetrievalMode::kShortlist, velocities))->retrieve(c.reference, c.query, 60);
  const Retrieval exhaustive =
      make_retriever(options(RetrievalMode::kExhaustive, velocities))->retrieve(c.reference, c.query, 60);
  ASSERT_EQ(shortlist.indices.sizes(), exhaustive.indices.sizes());
  // Ranks by distance agree; frames sharing a window at a bound may swap among equal distances.
  EXPECT_TRUE(torch::allclose(shortlist.distances, exhaustive.distances, 1e-5, 1e-6));
  // And the velocities matter here: the minimum over slopes is below the diagonal's somewhere.
  const Retrieval diagonal = make_retriever(options(RetrievalMode::kExhaustive, {1.0}))->retrieve(c.reference, c.query, 60);
  EXPECT_TRUE((exhaustive.distances.select(1, 0) < diagonal.distances.select(1, 0) - 1e-3).any().item<bool>());
}

// Online, frame t of a w-frame trailing window pairs with map frame e - round(v (w-1)) +
// round(v t); by loops, with the border rule (the first end that fits) and warm-up.
float naive_online(const torch::Tensor& map, const torch::Tensor& bounds, const torch::Tensor& query, int64_t now,
                   int64_t w, const std::vector<double>& velocities, int64_t e) {
  float best = kInf;
  const int64_t start = bounds[e][0].item<int64_t>(), end = bounds[e][1].item<int64_t>();
  for (double v : velocities) {
    const int64_t back = std::llround(v * (w - 1));
    if (start + back >= end) continue;
    const int64_t last = std::max(e, start + back);
    double sum = 0;
    for (int64_t t = 0; t < w; ++t) {
      sum += (query[now - (w - 1) + t] - map[last - back + std::llround(v * t)]).norm().item<double>();
    }
    best = std::min(best, static_cast<float>(sum / w));
  }
  return best;
}

TEST(VelocityOnline, EqualsTheTrailingLoopDefinitionAndTheOfflineMatrix) {
  const int64_t n = 45;
  const torch::Tensor map = unit_rows(n, 8, 7), bounds = bounds_of({20, 3, 22});
  const torch::Tensor query = unit_rows(12, 8, 8);
  const std::vector<double> velocities = {0.8, 1.0, 1.5, 2.0};
  OnlineLocalizer localizer(map, bounds, L, velocities);
  // Per velocity, the offline matrix of the one query sequence.
  const torch::Tensor q_starts = window_starts(bounds_of({12}), L);
  std::vector<torch::Tensor> offline;
  for (double v : velocities) offline.push_back(velocity_distance_matrix(map, query, bounds, q_starts, L, {v}));
  for (int64_t now = 0; now < query.size(0); ++now) {
    const OnlineMatch match = localizer.localize(query[now], 3);
    const int64_t w = std::min<int64_t>(now + 1, L);
    for (int64_t e = 0; e < n; ++e) {
      const float expected = naive_online(map, bounds, query, now, w, velocities, e);
      const float got = localizer.scores()[e].item<float>();
      if (std::isinf(expected)) {
        EXPECT_TRUE(std::isinf(got)) << now << "," << e;
      } else {
        ASSERT_NEAR(got, expected, 1e-5) << now << "," << e;
      }
    }
    if (w < L || now < 6) continue;
    // A full trailing window is the centred window of query frame now - L/2 (within the query
    // sequence, unshifted for now - L/2 >= L/2 and now < the end): per velocity, the map frame e
    // it ends at is row e - round(v (L-1)) + round(v L/2) of the offline matrix, inside the
    // map's first sequence [0, 20) where no window shifts.
    for (int64_t e = 9; e < 20; ++e) {
      float best = kInf;
      for (size_t k = 0; k < velocities.size(); ++k) {
        const SlopeWindow sw = slope_window(velocities[k], L);
        const int64_t row = e - sw.offsets.back() + sw.lead;
        best = std::min(best, offline[k][row][now - L / 2].item<float>());
      }
      EXPECT_NEAR(localizer.scores()[e].item<float>(), best, 1e-5) << now << "," << e;
    }
  }
}

TEST(VelocityRetriever, RejectsBadVelocitiesNamingEvalVelocities) {
  const Case c;
  for (const std::vector<double>& bad :
       {std::vector<double>{}, std::vector<double>{0.0}, std::vector<double>{1.0, -2.0},
        std::vector<double>{std::nan("")}, std::vector<double>{INFINITY}}) {
    for (RetrievalMode mode : {RetrievalMode::kExhaustive, RetrievalMode::kShortlist, RetrievalMode::kOnline}) {
      const std::string message = test::user_error_message([&] { make_retriever(options(mode, bad)); });
      EXPECT_EQ(message.rfind("eval.velocities: expected", 0), 0u) << message;
    }
  }
}

}  // namespace velocity_test
}  // namespace seqmatchnet
