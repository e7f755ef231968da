// Train, val and test splits by distance along a route (data/route/route_splits.h): the cut
// points, the gap of the positive radius, queries kept off another split's places, and the
// one-line errors of bad shares and too short a route.

#include "seqmatchnet/data/route/route_splits.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

// n frames east along y = 0: frame i at `first + i * spacing` metres.
Matrix<double> along_x(int64_t n, double spacing, double first) {
  Matrix<double> p(n, 2);
  for (int64_t i = 0; i < n; ++i) p(i, 0) = first + spacing * static_cast<double>(i);
  return p;
}

TEST(RouteSplits, CutsByLengthWithAGapAndKeepsQueriesOffOtherSplitsPlaces) {
  // 60 reference frames 16 m apart (944 m): train below 660.8 m, val from 670.8 m (after the 10 m
  // gap) below 755.2 m, test from 765.2 m. Query frame j lies 9 m past reference frame j: its
  // nearest reference frame is j + 1 (7 m), and frame j is 9 m away too, so the query frames
  // between two splits' frames (41, 47) belong to neither.
  const RouteSplits s = split_by_distance(along_x(60, 16, 0), along_x(59, 16, 9), {70, 10, 20}, 10, 5, "r/", "q/");
  EXPECT_DOUBLE_EQ(s.route_metres, 944);
  EXPECT_EQ(s.train.reference, (std::vector<int64_t>{0, 42}));
  EXPECT_EQ(s.val.reference, (std::vector<int64_t>{42, 48}));
  EXPECT_EQ(s.test.reference, (std::vector<int64_t>{48, 60}));
  EXPECT_EQ(s.train.query, (std::vector<int64_t>{0, 41}));
  EXPECT_EQ(s.val.query, (std::vector<int64_t>{42, 47}));
  EXPECT_EQ(s.test.query, (std::vector<int64_t>{48, 59}));
  EXPECT_EQ(s.val.reference_frames, 6);
  EXPECT_EQ(s.test.query_frames, 11);
  EXPECT_NEAR(s.val.from_metres, 660.8, 1e-9);
  EXPECT_NEAR(s.val.to_metres, 755.2, 1e-9);
}

TEST(RouteSplits, AGapDropsTheFramesJustPastABoundaryAndAZeroShareLeavesASplitOut) {
  // 100 frames 5 m apart (495 m), 80 / 0 / 20: train below 396 m, test from 406 m (frames 80
  // and 81, at 400 and 405 m, fall in the gap); no val. The query drives the same frames.
  const RouteSplits s = split_by_distance(along_x(100, 5, 0), along_x(100, 5, 0), {80, 0, 20}, 10, 5, "r/", "q/");
  EXPECT_EQ(s.train.reference, (std::vector<int64_t>{0, 80}));
  EXPECT_TRUE(s.val.reference.empty());
  EXPECT_TRUE(s.val.query.empty());
  EXPECT_EQ(s.test.reference, (std::vector<int64_t>{82, 100}));
  EXPECT_EQ(s.test.query, (std::vector<int64_t>{82, 100}));
}

TEST(RouteSplits, BadSharesAndTooShortARouteAreOneLine) {
  EXPECT_EQ(error_of([] { parse_split_shares("70,10", "--splits"); }),
            "--splits: '70,10': expected train, val and test percentages of the route's length, e.g. 70,10,20 (or none)");
  EXPECT_TRUE(contains(error_of([] { parse_split_shares("70,x,20", "--splits"); }), "--splits: '70,x,20': expected"));
  EXPECT_EQ(error_of([] { parse_split_shares("70,20,20", "--splits"); }),
            "--splits: 70,20,20: expected train, val and test percentages >= 0 that sum to 100 (e.g. 70,10,20)");
  const RouteSplitShares shares = parse_split_shares("60, 20,20", "--splits");
  EXPECT_DOUBLE_EQ(shares.val, 20);
  // 40 frames 5 m apart: val is 19.5 m less the 10 m gap, two frames.
  EXPECT_EQ(error_of([] { split_by_distance(along_x(40, 5, 0), along_x(40, 5, 0), {70, 10, 20}, 10, 5, "r/", "q/"); }),
            "r/: the val split (10 % of the 195 m route, less the 10 m gap) holds no 5 consecutive frames (at most 2): "
            "give a longer drive, other --splits (e.g. 60,20,20), or --splits none");
}

}  // namespace
}  // namespace seqmatchnet
