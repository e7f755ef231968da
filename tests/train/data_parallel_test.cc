// How data-parallel training shares a chunk among ranks, and the randomness keyed by (seed,
// epoch, query) that makes mining independent of the rank count.

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "seqmatchnet/train/data_parallel.h"

namespace seqmatchnet {
namespace {

TEST(ShardOf, ContiguousSharesThatTileTheRangeWithTheFirstRanksTakingTheRest) {
  // 10 items over 4 ranks: 3, 3, 2, 2.
  const size_t expected[4][2] = {{0, 3}, {3, 6}, {6, 8}, {8, 10}};
  for (int64_t r = 0; r < 4; ++r) {
    const Shard s = shard_of(10, r, 4);
    EXPECT_EQ(s.begin, expected[r][0]) << r;
    EXPECT_EQ(s.end, expected[r][1]) << r;
  }
  EXPECT_EQ(shard_of(1, 1, 2).size(), 0u);  // fewer items than ranks: some take none
  EXPECT_EQ(shard_of(1, 0, 2).size(), 1u);
  EXPECT_EQ(shard_of(7, 0, 1).size(), 7u);
}

TEST(KeyedRandomness, EpochOrderAndQueryStreamsDependOnlyOnTheirKeys) {
  const std::vector<int64_t> a = epoch_order(50, 7, 3);
  EXPECT_EQ(a, epoch_order(50, 7, 3));
  EXPECT_NE(a, epoch_order(50, 7, 4));
  EXPECT_NE(a, epoch_order(50, 8, 3));
  std::vector<int64_t> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int64_t i = 0; i < 50; ++i) EXPECT_EQ(sorted[static_cast<size_t>(i)], i);  // a permutation
  std::mt19937_64 q = query_rng(7, 3, 11), same = query_rng(7, 3, 11), other = query_rng(7, 3, 12);
  const uint64_t first = q();
  EXPECT_EQ(first, same());
  EXPECT_NE(first, other());
  EXPECT_NE(first, query_rng(7, 4, 11)());
}

}  // namespace
}  // namespace seqmatchnet
