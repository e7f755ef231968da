// The Retriever interface: each mode equals its definition (exhaustive top-k of the Eq. 4
// matrix, the online localiser frame by frame, the shortlist's exhaustive limit), both
// aggregations give the same ranks, and parameters_used() reports what was resolved.

#include "seqmatchnet/match/retriever.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/transform.h"
#include "tests/support/tensor_helpers.h"

namespace seqmatchnet {
namespace retriever_test {

using test::bounds_of;
using test::unit_rows;

struct Case {
  static constexpr int64_t L = 5;
  EmbeddedTraversal reference{unit_rows(60, 12, 1), bounds_of({25, 3, 32})};
  EmbeddedTraversal query{unit_rows(40, 12, 2), bounds_of({18, 22})};
};

RetrieverOptions options(RetrievalMode mode) {
  RetrieverOptions o;
  o.mode = mode;
  o.seq_len = Case::L;
  return o;
}

TEST(Retriever, ExhaustiveIsTheTopKOfTheEq4Matrix) {
  const Case c;
  const auto retriever = make_retriever(options(RetrievalMode::kExhaustive));
  const Retrieval top = retriever->retrieve(c.reference, c.query, 7);
  const Retrieval expected = retrieve_top_k(
      sequence_distance_matrix(c.reference.frames, c.query.frames, window_starts(c.reference.seq_bounds, Case::L),
                               window_starts(c.query.seq_bounds, Case::L), Case::L),
      7);
  EXPECT_TRUE(torch::equal(top.indices, expected.indices));
  EXPECT_TRUE(torch::allclose(top.distances, expected.distances));
  const nlohmann::json used = retriever->parameters_used();
  EXPECT_EQ(used["mode"], "exhaustive");
  EXPECT_EQ(used["aggregation"], "shifted");
  EXPECT_EQ(used["k"], 7);
}

TEST(Retriever, Conv2dAggregationGivesTheSameRanks) {
  const Case c;
  RetrieverOptions conv = options(RetrievalMode::kExhaustive);
  conv.aggregation = Aggregation::kConv2d;
  const Retrieval a = make_retriever(options(RetrievalMode::kExhaustive))->retrieve(c.reference, c.query, 5);
  const auto by_conv = make_retriever(conv);
  const Retrieval b = by_conv->retrieve(c.reference, c.query, 5);
  EXPECT_TRUE(torch::allclose(a.distances, b.distances, 1e-5, 1e-6));
  EXPECT_TRUE(torch::equal(a.indices.select(1, 0), b.indices.select(1, 0)));
  EXPECT_EQ(by_conv->parameters_used()["aggregation"], "conv2d");
  const torch::Tensor full_shifted = exhaustive_distances(c.reference, c.query, Case::L, Aggregation::kShiftedDiagonal);
  const torch::Tensor full_conv = exhaustive_distances(c.reference, c.query, Case::L, Aggregation::kConv2d);
  EXPECT_TRUE(torch::equal(torch::isinf(full_shifted), torch::isinf(full_conv)));
  const torch::Tensor finite = ~torch::isinf(full_shifted);
  EXPECT_TRUE(torch::allclose(full_shifted.masked_select(finite), full_conv.masked_select(finite), 1e-5, 1e-6));
}

TEST(Retriever, OnlineEqualsTheLocaliserFrameByFrame) {
  const Case c;
  const auto retriever = make_retriever(options(RetrievalMode::kOnline));
  const Retrieval top = retriever->retrieve(c.reference, c.query, 3);
  OnlineLocalizer localizer(c.reference.frames, c.reference.seq_bounds, Case::L);
  for (int64_t j = 0; j < c.query.frames.size(0); ++j) {
    if (j == 18) localizer.reset();  // the second query sequence starts
    const OnlineMatch m = localizer.localize(c.query.frames[j], 3);
    EXPECT_TRUE(torch::equal(top.indices[j], m.indices)) << j;
    EXPECT_TRUE(torch::allclose(top.distances[j], m.distances)) << j;
  }
  const nlohmann::json used = retriever->parameters_used();
  EXPECT_EQ(used["mode"], "online");
  EXPECT_TRUE(used.contains("latency_ms_median"));
}

TEST(Retriever, ShortlistWithKAtLeastNIsExhaustiveAndClipsToN) {
  const Case c;
  RetrieverOptions o = options(RetrievalMode::kShortlist);
  o.shortlist.k = 100;  // > N = 60 reference frames: every frame is a candidate
  const Retrieval top = make_retriever(o)->retrieve(c.reference, c.query, 100);
  const Retrieval exhaustive = make_retriever(options(RetrievalMode::kExhaustive))->retrieve(c.reference, c.query, 100);
  ASSERT_EQ(top.indices.sizes(), exhaustive.indices.sizes());
  EXPECT_EQ(top.indices.size(1), 60);
  // Ranks by distance agree; frames sharing a window at a bound may swap among equal distances.
  EXPECT_TRUE(torch::allclose(top.distances, exhaustive.distances, 1e-5, 1e-6));
}

TEST(Retriever, ShortlistReportsTheIvfListsItChose) {
  const EmbeddedTraversal reference{unit_rows(4000, 8, 3), bounds_of({4000})};
  const EmbeddedTraversal query{unit_rows(50, 8, 4), bounds_of({50})};
  RetrieverOptions o = options(RetrievalMode::kShortlist);
  o.shortlist.index = ShortlistIndex::kIvf;
  o.shortlist.k = 10;
  const auto retriever = make_retriever(o);
  retriever->retrieve(reference, query, 10);
  const nlohmann::json used = retriever->parameters_used();
  EXPECT_EQ(used["mode"], "shortlist");
  EXPECT_EQ(used["index"], "ivf");
  // nlist 0 = 4 sqrt(N) = 253, capped at N / 39 = 102; nprobe 0 = max(32, nlist / 4) = 32.
  EXPECT_EQ(used["nlist"], 102);
  EXPECT_EQ(used["nprobe"], 32);
  EXPECT_GT(used["candidates_per_query"].get<double>(), 0);
}

}  // namespace retriever_test
}  // namespace seqmatchnet
