// A distributed evaluation's shares (eval/shared_retrieval.h): every retriever's rows of a run of
// query frames, concatenated over the shares of 1, 2 or 3 workers, are the whole batch's rows
// (bit for bit), at share bounds that cut through windows and sequences; the shares are whole
// blocks of rows; the shares' parameters_used() combine into the whole batch's.

#include "seqmatchnet/eval/shared_retrieval.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "seqmatchnet/match/descriptor_retriever.h"
#include "seqmatchnet/match/hierarchical_retriever.h"
#include "tests/support/tensor_helpers.h"

namespace seqmatchnet {
namespace shared_retrieval_test {

using test::bounds_of;
using test::unit_rows;

constexpr int64_t kL = 5;

// Short sequences (one shorter than L: frames without a window), and a query of three blocks of
// rows (kQueryRowBlock, 1024), whose share bounds fall near a sequence's start (1024) and
// inside one (2048).
struct SharedCase {
  EmbeddedTraversal reference{unit_rows(90, 16, 1), bounds_of({40, 3, 47})};
  EmbeddedTraversal query{unit_rows(2300, 16, 2), bounds_of({1000, 2, 18, 1280})};
  EmbeddedTraversal reference_windows{unit_rows(90, 8, 3), bounds_of({40, 3, 47})};
  EmbeddedTraversal query_windows{unit_rows(2300, 8, 4), bounds_of({1000, 2, 18, 1280})};
};

// The rows of `make()`'s retriever for the shares of `workers` workers, concatenated; and its
// parameters_used() per share into *shares.
Retrieval in_shares(const std::function<std::unique_ptr<Retriever>()>& make, const EmbeddedTraversal& reference,
                    const EmbeddedTraversal& query, int64_t k, int64_t workers, std::vector<nlohmann::json>* shares,
                    std::vector<int64_t>* rows) {
  std::vector<torch::Tensor> indices, distances;
  for (int64_t r = 0; r < workers; ++r) {
    const QueryRows s = share_rows(query.frames.size(0), r, workers);
    const std::unique_ptr<Retriever> retriever = make();
    const Retrieval part = retriever->retrieve_rows(reference, query, k, s);
    EXPECT_EQ(part.indices.size(0), s.size());
    indices.push_back(part.indices.to(torch::kCPU));
    distances.push_back(part.distances.to(torch::kCPU));
    shares->push_back(retriever->parameters_used());
    rows->push_back(s.size());
  }
  return {torch::cat(indices), torch::cat(distances)};
}

// parameters_used() less its timings.
nlohmann::json untimed(nlohmann::json used) {
  for (const char* key : {"seconds", "latency_ms_median", "latency_ms_p95"}) used.erase(key);
  return used;
}

// For 1, 2 and 3 workers: the shares' rows are the whole batch's, and their parameters combine
// into the whole batch's (less the timings).
void expect_shares_give_the_whole(const std::string& what, const std::function<std::unique_ptr<Retriever>()>& make,
                                  const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k) {
  const std::unique_ptr<Retriever> whole_retriever = make();
  const Retrieval whole = whole_retriever->retrieve(reference, query, k);
  const nlohmann::json whole_used = untimed(whole_retriever->parameters_used());
  for (int64_t workers : {1, 2, 3}) {
    std::vector<nlohmann::json> shares;
    std::vector<int64_t> rows;
    const Retrieval parts = in_shares(make, reference, query, k, workers, &shares, &rows);
    EXPECT_TRUE(torch::equal(parts.indices, whole.indices.to(torch::kCPU))) << what << ", " << workers << " workers";
    EXPECT_TRUE(torch::equal(parts.distances, whole.distances.to(torch::kCPU))) << what << ", " << workers << " workers";
    EXPECT_EQ(untimed(combine_share_parameters(shares, rows)), whole_used) << what << ", " << workers << " workers";
  }
}

RetrieverOptions retriever_options(RetrievalMode mode, std::vector<double> velocities = {1.0},
                                   Aggregation aggregation = Aggregation::kShiftedDiagonal) {
  RetrieverOptions o;
  o.mode = mode;
  o.seq_len = kL;
  o.velocities = std::move(velocities);
  o.aggregation = aggregation;
  o.shortlist.k = 10;
  return o;
}

TEST(SharedRetrieval, EverySequenceMatchingModesSharesAreItsWholeBatch) {
  const SharedCase c;
  const struct {
    const char* what;
    RetrieverOptions options;
  } modes[] = {
      {"exhaustive", retriever_options(RetrievalMode::kExhaustive)},
      {"exhaustive conv2d", retriever_options(RetrievalMode::kExhaustive, {1.0}, Aggregation::kConv2d)},
      {"exhaustive velocities", retriever_options(RetrievalMode::kExhaustive, {0.8, 1.0, 1.5})},
      {"shortlist", retriever_options(RetrievalMode::kShortlist)},
      {"shortlist velocities", retriever_options(RetrievalMode::kShortlist, {1.0, 2.0})},
      {"online", retriever_options(RetrievalMode::kOnline)},
      {"online velocities", retriever_options(RetrievalMode::kOnline, {1.0, 1.5})},
  };
  for (const auto& mode : modes) {
    expect_shares_give_the_whole(
        mode.what, [&] { return make_retriever(mode.options); }, c.reference, c.query, 12);
  }
}

TEST(SharedRetrieval, DescriptorAndHierarchicalSharesAreTheirWholeBatch) {
  const SharedCase c;
  ShortlistOptions faiss;
  faiss.enabled = true;
  faiss.k = 10;
  expect_shares_give_the_whole(
      "descriptor", [&] { return make_descriptor_retriever({kL, {}}); }, c.reference_windows, c.query_windows, 12);
  expect_shares_give_the_whole(
      "descriptor faiss", [&] { return make_descriptor_retriever({kL, faiss}); }, c.reference_windows,
      c.query_windows, 12);
  HierarchicalRetrieverOptions h;
  h.k = 8;
  h.seq_len = kL;
  expect_shares_give_the_whole(
      "hierarchical", [&] { return make_hierarchical_retriever(c.reference_windows, c.query_windows, h); },
      c.reference, c.query, 12);
}

TEST(SharedRetrieval, SharesAreWholeBlocksOfRowsTheFirstRanksTakingTheRest) {
  // 2300 rows: blocks [0, 1024), [1024, 2048), [2048, 2300).
  ASSERT_EQ(kQueryRowBlock, 1024);
  EXPECT_EQ(share_rows(2300, 0, 2).begin, 0);
  EXPECT_EQ(share_rows(2300, 0, 2).end, 2048);
  EXPECT_EQ(share_rows(2300, 1, 2).begin, 2048);
  EXPECT_EQ(share_rows(2300, 1, 2).end, 2300);
  EXPECT_EQ(share_rows(2300, 2, 3).begin, 2048);
  EXPECT_EQ(share_rows(2300, 0, 1).size(), 2300);
  // Fewer blocks than ranks: the last take none.
  EXPECT_EQ(share_rows(100, 0, 2).size(), 100);
  EXPECT_EQ(share_rows(100, 1, 2).size(), 0);
  EXPECT_EQ(share_rows(100, 1, 2).begin, 100);
}

TEST(SharedRetrieval, ShareParametersCombineIntoTheWholeBatchs) {
  // The shortlist's mean candidates: counts 30 over 4 rows and 21 over 3 rows are 51 over 7.
  const nlohmann::json a = {{"mode", "shortlist"}, {"candidates_per_query", 30.0 / 4}, {"seconds", 2.0}};
  const nlohmann::json b = {{"mode", "shortlist"}, {"candidates_per_query", 21.0 / 3}, {"seconds", 3.5}};
  const nlohmann::json none = {{"mode", "shortlist"}, {"candidates_per_query", 0.0}, {"seconds", 0.1}};
  const nlohmann::json combined = combine_share_parameters({a, b, none}, {4, 3, 0});
  EXPECT_EQ(combined["candidates_per_query"].get<double>(), 51.0 / 7);
  EXPECT_EQ(combined["seconds"].get<double>(), 3.5);  // the slowest share
  EXPECT_EQ(combined["mode"], "shortlist");
  // A constant (the descriptor retriever's k) stays itself, an integer.
  const nlohmann::json k = {{"mode", "descriptor"}, {"candidates_per_query", 100}};
  EXPECT_EQ(combine_share_parameters({k, k}, {5, 4}), k);
}

}  // namespace shared_retrieval_test
}  // namespace seqmatchnet
