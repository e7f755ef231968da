// data.query_frame_drop: Traversal::drop_frames and its use by select_split (a query driven
// faster, or with frames lost, along the same ground truth).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/traversal.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace frame_drop_test {

using test::column;
using test::contains;
using test::error_of;
using test::numbered;

TEST(FrameDrop, DropsAboutTheShareKeepingPositionsInOrderAndIsAFunctionOfTheSeed) {
  const Traversal t = numbered(2000);
  const Traversal a = t.drop_frames(0.3, 5), b = t.drop_frames(0.3, 5), c = t.drop_frames(0.3, 6);
  EXPECT_GT(a.size(), 1300);  // 1400 expected; binomial sd ~20
  EXPECT_LT(a.size(), 1500);
  const std::vector<int64_t> kept = column(a.positions, 0);
  for (size_t k = 1; k < kept.size(); ++k) ASSERT_LT(kept[k - 1], kept[k]);
  EXPECT_EQ(kept, column(b.positions, 0));
  EXPECT_NE(kept, column(c.positions, 0));
  EXPECT_EQ(a.descriptors.size(0), a.size());
  EXPECT_EQ(t.drop_frames(0.0, 5).size(), 2000);
}

TEST(FrameDrop, TheKeptFramesOfASequenceFormOneSequence) {
  // Sequences [0, 10) and [10, 30).
  Matrix<int64_t> bounds(30, 2);
  for (int64_t i = 0; i < 30; ++i) {
    bounds(i, 0) = i < 10 ? 0 : 10;
    bounds(i, 1) = i < 10 ? 10 : 30;
  }
  const Traversal d = numbered(30, bounds).drop_frames(0.5, 3);
  const std::vector<int64_t> pos = column(d.positions, 0), start = column(d.seq_bounds, 0), end = column(d.seq_bounds, 1);
  int64_t first_of_second = 0;
  while (pos[static_cast<size_t>(first_of_second)] < 10) ++first_of_second;
  for (int64_t k = 0; k < d.size(); ++k) {
    const bool second = pos[static_cast<size_t>(k)] >= 10;
    EXPECT_EQ(start[static_cast<size_t>(k)], second ? first_of_second : 0) << k;
    EXPECT_EQ(end[static_cast<size_t>(k)], second ? d.size() : first_of_second) << k;
  }
}

TEST(FrameDrop, SelectSplitDropsQueryFramesOnlyAfterTheRangesInFileNumbering) {
  DataOptions o;
  o.source = DataSource::kFiles;
  o.reference = {"r.npy", "r_pos.npy", ""};
  o.query = {"q.npy", "q_pos.npy", ""};
  o.splits.test = {{100, 400}, {100, 400}};
  o.query_frame_drop = 0.3;
  Dataset data{numbered(500), numbered(500), DataOptions{}};
  data.options = o;
  const SplitData s = *select_split(data, SplitName::kTest, false, 5);
  EXPECT_EQ(s.reference.size(), 300);
  EXPECT_LT(s.query.size(), 240);
  EXPECT_GT(s.query.size(), 180);
  const std::vector<int64_t> pos = column(s.query.positions, 0);
  EXPECT_GE(pos.front(), 100);
  EXPECT_LT(pos.back(), 400);
  // Validation and test draw independently.
  o.splits.val = {{100, 400}, {100, 400}};
  data.options = o;
  EXPECT_NE(column(select_split(data, SplitName::kVal, false, 5)->query.positions, 0), pos);
}

TEST(FrameDrop, BadSharesNameTheKey) {
  for (double bad : {-0.1, 0.95, std::nan("")}) {
    DataOptions o;
    o.query_frame_drop = bad;
    const std::string e = error_of([&] { o.check("data"); });
    EXPECT_TRUE(contains(e, "data.query_frame_drop: expected")) << e;
  }
}

}  // namespace frame_drop_test
}  // namespace seqmatchnet
