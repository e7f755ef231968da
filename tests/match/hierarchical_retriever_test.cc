// Hierarchical retrieval (match/hierarchical_retriever.h): with k >= N it is the re-ranking
// model alone; with k < N its first k ranks are the shortlist's k windows in sequence-distance
// order, and the ranks beyond keep the shortlist's order.

#include "seqmatchnet/match/hierarchical_retriever.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/descriptor_retriever.h"
#include "tests/support/tensor_helpers.h"

namespace seqmatchnet {
namespace {

using test::bounds_of;
using test::unit_rows;

constexpr int64_t kL = 5;

struct Case {
  // Frame embeddings, and independent "descriptors" of the same frames for the shortlist.
  EmbeddedTraversal reference{unit_rows(60, 12, 1), bounds_of({25, 3, 32})};
  EmbeddedTraversal query{unit_rows(40, 12, 2), bounds_of({18, 4, 18})};
  EmbeddedTraversal shortlist_reference{unit_rows(60, 6, 3), bounds_of({25, 3, 32})};
  EmbeddedTraversal shortlist_query{unit_rows(40, 6, 4), bounds_of({18, 4, 18})};
};

std::unique_ptr<Retriever> hierarchical(const Case& c, int64_t k) {
  HierarchicalRetrieverOptions o;
  o.k = k;
  o.seq_len = kL;
  return make_hierarchical_retriever(c.shortlist_reference, c.shortlist_query, o);
}

TEST(HierarchicalRetriever, KAtLeastNIsTheReRankerAlone) {
  const Case c;
  RetrieverOptions exhaustive;
  exhaustive.seq_len = kL;
  const Retrieval alone = make_retriever(exhaustive)->retrieve(c.reference, c.query, 10);
  const torch::Tensor sequence = exhaustive_distances(c.reference, c.query, kL, Aggregation::kShiftedDiagonal);
  const auto h = hierarchical(c, 60);
  const Retrieval top = h->retrieve(c.reference, c.query, 10);
  const torch::Tensor has_window = window_starts(c.query.seq_bounds, kL) >= 0;
  for (int64_t j = 0; j < 40; ++j) {
    if (!has_window[j].item<bool>()) {
      EXPECT_TRUE((top.indices[j] == -1).all().item<bool>()) << "query " << j;
      continue;
    }
    // The same ranking; frames whose windows were shifted inward to one start tie, in any order.
    EXPECT_TRUE(torch::allclose(top.distances[j], alone.distances[j], 1e-5, 1e-6)) << "query " << j;
    for (int64_t r = 0; r < 10; ++r) {
      EXPECT_NEAR(sequence[top.indices[j][r].item<int64_t>()][j].item<float>(), alone.distances[j][r].item<float>(), 1e-5)
          << "query " << j << " rank " << r;
    }
  }
  EXPECT_EQ(h->parameters_used()["mode"], "hierarchical");
  EXPECT_EQ(h->parameters_used()["shortlist_k"], 60);
}

// The candidates' frame pairs (the default) and the full columns convolved (kConv2d) rank alike.
TEST(HierarchicalRetriever, PairsAndFullColumnsGiveTheSameReRanking) {
  const Case c;
  for (const int64_t k : {int64_t{7}, int64_t{60}}) {
    HierarchicalRetrieverOptions o;
    o.k = k;
    o.seq_len = kL;
    const Retrieval pairs = make_hierarchical_retriever(c.shortlist_reference, c.shortlist_query, o)
                                ->retrieve(c.reference, c.query, 10);
    o.aggregation = Aggregation::kConv2d;
    const Retrieval columns = make_hierarchical_retriever(c.shortlist_reference, c.shortlist_query, o)
                                  ->retrieve(c.reference, c.query, 10);
    EXPECT_TRUE(torch::equal(pairs.distances.isinf(), columns.distances.isinf())) << "k " << k;
    const torch::Tensor finite = pairs.distances.isfinite();
    EXPECT_TRUE(torch::allclose(pairs.distances.masked_select(finite), columns.distances.masked_select(finite), 1e-5,
                                1e-6))
        << "k " << k;
    // The same windows in the same order (frames whose windows were shifted inward to one start
    // are one window and tie, in any order).
    const torch::Tensor starts = window_starts(c.reference.seq_bounds, kL);
    const auto start_of = [&](const torch::Tensor& idx) {
      return starts.index_select(0, idx.clamp_min(0).flatten()).view_as(idx).masked_fill_(idx < 0, -2);
    };
    EXPECT_TRUE(torch::equal(start_of(pairs.indices), start_of(columns.indices))) << "k " << k;
  }
}

TEST(HierarchicalRetriever, SmallKReRanksTheShortlistAndKeepsItsOrderBeyond) {
  const Case c;
  const Retrieval first = make_descriptor_retriever({kL, {}})->retrieve(c.shortlist_reference, c.shortlist_query, 8);
  const Retrieval top = hierarchical(c, 3)->retrieve(c.reference, c.query, 8);
  const torch::Tensor sequence = exhaustive_distances(c.reference, c.query, kL, Aggregation::kShiftedDiagonal);
  for (int64_t j : {0, 9, 17, 22, 39}) {
    std::vector<int64_t> expected(first.indices[j].data_ptr<int64_t>(), first.indices[j].data_ptr<int64_t>() + 3);
    // By sequence distance, ties (windows shifted inward to one start) by the smaller index.
    std::sort(expected.begin(), expected.end(), [&](int64_t a, int64_t b) {
      const float da = sequence[a][j].item<float>(), db = sequence[b][j].item<float>();
      return da < db || (da == db && a < b);
    });
    for (int64_t r = 0; r < 3; ++r) {
      EXPECT_EQ(top.indices[j][r].item<int64_t>(), expected[static_cast<size_t>(r)]) << "query " << j << " rank " << r;
      EXPECT_NEAR(top.distances[j][r].item<float>(), sequence[expected[static_cast<size_t>(r)]][j].item<float>(), 1e-5);
    }
    EXPECT_TRUE(torch::equal(top.indices[j].slice(0, 3), first.indices[j].slice(0, 3))) << "query " << j;
    EXPECT_TRUE(top.distances[j].slice(0, 3).isinf().all().item<bool>());
  }
}

}  // namespace
}  // namespace seqmatchnet
