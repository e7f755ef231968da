// Splits made of several frame ranges: Traversal::slice(ranges), the data.splits keys and
// select_split.

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/data/windows.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace split_ranges_test {

using test::column;
using test::contains;
using test::error_of;
using test::numbered;

TEST(SplitRanges, SliceOfSeveralRangesPutsABoundBetweenThem) {
  const Traversal s = numbered(10).slice({{1, 4}, {6, 9}});
  EXPECT_EQ(s.size(), 6);
  EXPECT_EQ(s.name, "t[1:4,6:9]");
  EXPECT_EQ(column(s.positions, 0), (std::vector<int64_t>{1, 2, 3, 6, 7, 8}));
  EXPECT_EQ(column(s.seq_bounds, 0), (std::vector<int64_t>{0, 0, 0, 3, 3, 3}));
  EXPECT_EQ(column(s.seq_bounds, 1), (std::vector<int64_t>{3, 3, 3, 6, 6, 6}));
  // No window of 3 frames spans the gap: frame 2 (position 3) and frame 3 (position 6) get
  // windows inside their own ranges.
  const torch::Tensor starts = window_starts(s.seq_bounds, 3);
  EXPECT_EQ(starts[2].item<int64_t>(), 0);
  EXPECT_EQ(starts[3].item<int64_t>(), 3);
}

TEST(SplitRanges, BoundsInsideARangeAreKept) {
  Matrix<int64_t> b(10, 2);
  for (int64_t i = 0; i < 10; ++i) {
    b(i, 0) = i < 5 ? 0 : 5;
    b(i, 1) = i < 5 ? 5 : 10;
  }
  const Traversal s = numbered(10, b).slice({{3, 7}, {8, 10}});
  EXPECT_EQ(column(s.seq_bounds, 0), (std::vector<int64_t>{0, 0, 2, 2, 4, 4}));
  EXPECT_EQ(column(s.seq_bounds, 1), (std::vector<int64_t>{2, 2, 4, 4, 6, 6}));
}

TEST(SplitRanges, OneRangeIsThePlainSlice) {
  const Traversal t = numbered(10);
  const Traversal a = t.slice({{2, 7}}), b = t.slice(2, 7);
  EXPECT_EQ(a.name, b.name);
  EXPECT_TRUE(a.seq_bounds.equal(b.seq_bounds));
  EXPECT_TRUE(a.positions.equal(b.positions));
}

// `data` with its options set to `o`, as load_dataset would return it.
Dataset with(Dataset data, const DataOptions& o) {
  data.options = o;
  return data;
}

DataOptions files_options() {
  DataOptions o;
  o.source = DataSource::kFiles;
  o.reference = {"r.npy", "r_pos.npy", ""};
  o.query = {"q.npy", "q_pos.npy", ""};
  return o;
}

TEST(SplitRanges, SelectSplitConcatenatesPairs) {
  Dataset data{numbered(20), numbered(20), DataOptions{}};
  DataOptions o = files_options();
  o.splits.train = {{0, 5, 10, 15}, {2, 8}};
  const SplitData s = *select_split(with(data, o), SplitName::kTrain, false, 3);
  EXPECT_EQ(s.reference.size(), 10);
  EXPECT_EQ(column(s.reference.positions, 0)[5], 10);
  EXPECT_EQ(column(s.reference.seq_bounds, 0)[5], 5);
  EXPECT_EQ(s.query.size(), 6);
}

TEST(SplitRanges, ARangeOutsideTheTraversalNamesItself) {
  Dataset data{numbered(20), numbered(20), DataOptions{}};
  DataOptions o = files_options();
  o.splits.test = {{0, 5, 10, 25}, {0, 5}};
  const std::string e = error_of([&] { select_split(with(data, o), SplitName::kTest, false, 3); });
  EXPECT_TRUE(contains(e, "data.splits.test.reference: [10, 25) is outside"));
}

TEST(SplitRanges, TooShortRangesHaveNoWindow) {
  Dataset data{numbered(20), numbered(20), DataOptions{}};
  DataOptions o = files_options();
  o.splits.val = {{0, 2, 10, 12}, {0, 5}};  // 4 frames, but no range holds 3
  const std::string e = error_of([&] { select_split(with(data, o), SplitName::kVal, false, 3); });
  EXPECT_TRUE(contains(e, "sequence length 3"));
}

TEST(SplitRanges, CheckRejectsOddOverlappingOrDecreasingPairs) {
  for (const std::vector<int64_t>& bad : {std::vector<int64_t>{0, 5, 9}, {0, 5, 4, 8}, {10, 12, 0, 5}, {0, 5, 7, 7}}) {
    DataOptions o = files_options();
    o.splits.train = {bad, {0, 5}};
    const std::string e = error_of([&] { o.check("data"); });
    EXPECT_TRUE(contains(e, "data.splits.train.reference"));
    EXPECT_TRUE(contains(e, "increasing order"));
  }
  DataOptions ok = files_options();
  ok.splits.train = {{0, 5, 5, 8, 10, 12}, {0, 5}};  // touching ranges are allowed
  EXPECT_NO_THROW(ok.check("data"));
}

}  // namespace split_ranges_test
}  // namespace seqmatchnet
