// The live localiser: global search is `match --online` exactly, tracking scores what global
// scores (on fewer frames) and wins where places alias, and the state follows its hysteresis.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <memory>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/eval/precision_recall.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "seqmatchnet/localize/track_scorer.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/match/retriever.h"
#include "seqmatchnet/model/transform.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

// A map in memory of raw (already unit) descriptors: no model, positions (i, 0) unless given.
std::shared_ptr<const LoadedMap> memory_map(const torch::Tensor& frames, const torch::Tensor& bounds, int64_t seq_len,
                                            std::vector<double> velocities = {1.0}, double radius = 2,
                                            torch::Tensor positions = {}) {
  auto map = std::make_shared<LoadedMap>();
  const int64_t n = frames.size(0);
  map->dir = "memory-map";
  map->descriptors = frames.contiguous();
  map->seq_bounds = bounds;
  map->positions = positions.defined()
                       ? positions
                       : torch::stack({torch::arange(n, torch::kFloat64), torch::zeros({n}, torch::kFloat64)}, 1);
  for (int64_t i = 0; i < n; ++i) map->names.push_back("map" + std::to_string(i));
  MapManifest& m = map->manifest;
  m.model = MapModelKind::kNone;
  m.input.kind = MapInputKind::kDescriptors;
  m.input.dim = m.dim = frames.size(1);
  m.seq_len = seq_len;
  m.velocities = std::move(velocities);
  m.frames = n;
  m.position_dims = map->positions.size(1);
  m.radius = radius;
  return map;
}

LocalizedFrame localize_row(Localizer& l, const torch::Tensor& row, const std::string& name, double time = NAN) {
  const torch::Tensor r = row.contiguous();
  return l.localize_embedded(r.data_ptr<float>(), r.size(0), name, time);
}

TEST(Localizer, GlobalSearchIsMatchOnlineExactlyWithItsConfidence) {
  const int64_t n = 300, d = 32, m = 120, L = 5;
  const torch::Tensor map_frames = test::unit_rows(n, d, 11);
  // The query drives map frames 40.. with noise, in two sequences (the second restarts the window).
  torch::manual_seed(12);
  const torch::Tensor query = l2_normalise(map_frames.slice(0, 40, 40 + m) + 0.4 * torch::randn({m, d}));
  const torch::Tensor query_bounds = test::bounds_of({70, 50});
  const torch::Tensor map_bounds = test::bounds_of({150, 3, 147});  // a map sequence shorter than L
  const auto map = memory_map(map_frames, map_bounds, L, {1.0, 1.5});

  RetrieverOptions ro;
  ro.mode = RetrievalMode::kOnline;
  ro.seq_len = L;
  ro.velocities = {1.0, 1.5};
  const Retrieval expected = make_retriever(ro)->retrieve({map_frames, map_bounds}, {query, query_bounds}, kConfidenceRanks);
  const torch::Tensor confidence = match_confidence(expected.indices, expected.distances, map->positions, 2.0);

  LocalizerOptions o;
  o.search = SearchMode::kGlobal;
  o.threshold = 0.5;
  Localizer localizer(map, o);
  for (int64_t j = 0; j < m; ++j) {
    if (j == 70) localizer.reset();
    const LocalizedFrame row = localize_row(localizer, query[j], "q" + std::to_string(j));
    EXPECT_EQ(row.search, SearchMode::kGlobal);
    EXPECT_EQ(row.reference, expected.indices[j][0].item<int64_t>()) << j;
    EXPECT_EQ(static_cast<float>(row.distance), expected.distances[j][0].item<float>()) << j;
    EXPECT_EQ(row.confidence, confidence[j].item<double>()) << j;
    EXPECT_EQ(row.window, std::min<int64_t>(j < 70 ? j + 1 : j - 69, L));
    EXPECT_EQ(row.reference_name, "map" + std::to_string(row.reference));
    EXPECT_EQ(row.x, static_cast<double>(row.reference));
  }
}

TEST(TrackScorer, ScoresWhatTheOnlineLocalizerScoresOnTheSameFrames) {
  const int64_t n = 90, d = 16, L = 5;
  const torch::Tensor map_frames = test::unit_rows(n, d, 21);
  const torch::Tensor bounds = test::bounds_of({30, 2, 58});
  const torch::Tensor query = test::unit_rows(9, d, 22);
  const std::vector<double> velocities = {0.8, 1.0, 1.6};
  OnlineLocalizer online(map_frames, bounds, L, velocities);
  const TrackScorer scorer(map_frames, bounds, L, velocities);
  for (int64_t t = 0; t < query.size(0); ++t) {
    online.localize(query[t], 1);
    const int64_t w = std::min<int64_t>(t + 1, L);
    const torch::Tensor recent = query.slice(0, t + 1 - w, t + 1).flip(0);  // newest first
    for (const auto& [lo, hi] : {std::pair<int64_t, int64_t>{0, 90}, {25, 40}, {31, 32}, {70, 90}}) {
      const torch::Tensor got = scorer.scores(recent, lo, hi);
      const torch::Tensor want = online.scores().slice(0, lo, hi);
      ASSERT_EQ(got.size(0), hi - lo);
      EXPECT_TRUE(torch::equal(torch::isinf(got), torch::isinf(want))) << "t=" << t << " [" << lo << ", " << hi << ")";
      const torch::Tensor finite = ~torch::isinf(want);
      EXPECT_TRUE(torch::allclose(got.masked_select(finite), want.masked_select(finite), 1e-5, 1e-6))
          << "t=" << t << " [" << lo << ", " << hi << ")";
    }
  }
}

// A route whose second half looks like its first (a loop driven twice under other light): the
// whole map cannot tell the copies apart, tracking from a distinctive start can.
TEST(Localizer, TrackingFollowsTheRouteWhereGlobalSearchAliases) {
  const int64_t d = 32, L = 5;
  const torch::Tensor start = test::unit_rows(50, d, 31), loop = test::unit_rows(100, d, 32);
  // The loop's two passes, each the loop seen with its own noise: to a query of the loop itself
  // they are equally near.
  torch::manual_seed(33);
  const torch::Tensor first = l2_normalise(loop + 0.05 * torch::randn(loop.sizes()));
  const torch::Tensor second = l2_normalise(loop + 0.05 * torch::randn(loop.sizes()));
  const torch::Tensor map_frames = torch::cat({start, first, second});  // frames 0..49, 50..149, 150..249
  const auto map = memory_map(map_frames, test::bounds_of({250}), L);
  // The query drives the start and then the loop (map frames 0..149 are the right ones).
  torch::manual_seed(34);
  const torch::Tensor query = l2_normalise(torch::cat({start, loop}) + 0.1 * torch::randn({150, d}));
  int64_t right[2] = {0, 0}, tracked = 0;
  for (const SearchMode search : {SearchMode::kGlobal, SearchMode::kTrack}) {
    LocalizerOptions o;
    o.search = search;
    o.threshold = 0.6;
    o.track_window = 20;
    Localizer localizer(map, o);
    for (int64_t j = 0; j < 150; ++j) {
      const LocalizedFrame row = localize_row(localizer, query[j], std::to_string(j));
      right[search == SearchMode::kTrack] += std::abs(row.reference - j) <= 2 ? 1 : 0;
      if (search == SearchMode::kTrack && row.search == SearchMode::kTrack) ++tracked;
    }
  }
  // Global picks either copy of the loop (about half wrong there); tracking stays on the first.
  EXPECT_GE(right[1], 145) << "global " << right[0] << ", tracking " << right[1];
  EXPECT_LE(right[0], 125) << "global " << right[0] << ", tracking " << right[1];
  EXPECT_GE(tracked, 140);
}

TEST(Localizer, OneAcceptedMatchLocalisesAndLostAfterMissesLose) {
  const int64_t d = 32, L = 3;
  const torch::Tensor map_frames = test::unit_rows(200, d, 41);
  const auto map = memory_map(map_frames, test::bounds_of({200}), L);
  torch::manual_seed(42);
  // 20 frames on the map, 12 of noise (a tunnel), 20 on the map again further on.
  const torch::Tensor on = l2_normalise(map_frames.slice(0, 30, 50) + 0.05 * torch::randn({20, d}));
  const torch::Tensor noise = test::unit_rows(12, d, 43);
  const torch::Tensor again = l2_normalise(map_frames.slice(0, 120, 140) + 0.05 * torch::randn({20, d}));
  const torch::Tensor query = torch::cat({on, noise, again});
  LocalizerOptions o;
  o.threshold = 0.5;
  o.lost_after = 4;
  Localizer localizer(map, o);
  LocalizerState state = LocalizerState::kLost;
  int64_t misses = 0, localised_unaccepted = 0, lost_rows = 0;
  for (int64_t j = 0; j < query.size(0); ++j) {
    const LocalizedFrame row = localize_row(localizer, query[j], std::to_string(j));
    // Lost, a frame searches the whole map; localised (after an accepted match), it tracks.
    EXPECT_EQ(row.search == SearchMode::kTrack, state == LocalizerState::kLocalised) << j;
    // The documented rule, replayed on the rows.
    if (row.accepted) {
      state = LocalizerState::kLocalised;
      misses = 0;
    } else if (++misses >= o.lost_after) {
      state = LocalizerState::kLost;
    }
    EXPECT_EQ(row.state, state) << j;
    localised_unaccepted += row.state == LocalizerState::kLocalised && !row.accepted ? 1 : 0;
    lost_rows += row.state == LocalizerState::kLost ? 1 : 0;
    if (j < 20 || j >= 36) EXPECT_TRUE(row.accepted) << j;  // on the map, once the window is past the tunnel
  }
  EXPECT_EQ(localised_unaccepted, o.lost_after - 1);  // the tunnel's first misses keep the state
  EXPECT_GE(lost_rows, 1);
}


TEST(Localizer, ASkippedFrameOrATimeGapRestartsTheWindow) {
  const int64_t d = 16, L = 4;
  const torch::Tensor map_frames = test::unit_rows(60, d, 51);
  const auto map = memory_map(map_frames, test::bounds_of({60}), L);
  LocalizerOptions o;
  o.search = SearchMode::kGlobal;
  o.max_gap_seconds = 1.0;
  Localizer localizer(map, o);
  Localizer fresh(map, o);
  EXPECT_EQ(localize_row(localizer, map_frames[10], "a", 0.0).window, 1);
  EXPECT_EQ(localize_row(localizer, map_frames[11], "b", 0.5).window, 2);
  const LocalizedFrame skipped = localizer.skip("c.png", 1.0, "c.png: cannot decode");
  EXPECT_EQ(skipped.state, LocalizerState::kSkipped);
  EXPECT_EQ(skipped.frame, 2);
  EXPECT_EQ(skipped.reference, -1);
  EXPECT_EQ(skipped.error, "c.png: cannot decode");
  // After the skip the window starts again: the row is a fresh localiser's first.
  const LocalizedFrame after = localize_row(localizer, map_frames[13], "d", 1.5);
  const LocalizedFrame first = localize_row(fresh, map_frames[13], "d", 1.5);
  EXPECT_EQ(after.frame, 3);
  EXPECT_EQ(after.window, 1);
  EXPECT_EQ(after.reference, first.reference);
  EXPECT_EQ(after.distance, first.distance);
  EXPECT_EQ(localize_row(localizer, map_frames[14], "e", 2.0).window, 2);
  EXPECT_EQ(localize_row(localizer, map_frames[15], "f", 9.0).window, 1);  // 7 s after the last frame
  EXPECT_EQ(localize_row(localizer, map_frames[16], "g", NAN).window, 2);  // an unknown time is no gap
}

TEST(Localizer, RefusesADescriptorOfAnotherDimension) {
  const auto map = memory_map(test::unit_rows(20, 8, 61), test::bounds_of({20}), 3);
  Localizer localizer(map, LocalizerOptions{});
  const std::vector<float> row(5, 0.1f);
  EXPECT_EQ(test::error_of([&] { localizer.localize_descriptor(row.data(), 5, "q.npy row 0"); }),
            "q.npy row 0: a 5-D descriptor, the map takes 8-D");
  LocalizerOptions bad;
  bad.track_window = 0;
  EXPECT_TRUE(test::contains(test::error_of([&] { Localizer l(map, bad); }), "localize.track_window: expected at least 1"));
}

// Two map places that look the same 5 m apart: both are near-best, and their spread is the
// covariance of their offsets from the best one.
TEST(Localizer, TheSpreadIsTheCovarianceOfTheNearBestPlaces) {
  const int64_t d = 16;
  torch::Tensor frames = test::unit_rows(30, d, 71);
  frames[20].copy_(frames[7]);
  torch::Tensor positions = torch::zeros({30, 2}, torch::kFloat64);
  for (int64_t i = 0; i < 30; ++i) positions[i][0] = 100.0 * i;
  positions[7][0] = 10.0;
  positions[7][1] = 20.0;
  positions[20][0] = 13.0;
  positions[20][1] = 24.0;
  const auto map = memory_map(frames, test::bounds_of({30}), 1, {1.0}, 1.0, positions);
  LocalizerOptions o;
  o.top_k = 3;
  Localizer localizer(map, o);
  const LocalizedFrame row = localize_row(localizer, frames[7], "q");
  EXPECT_TRUE(row.reference == 7 || row.reference == 20) << row.reference;
  EXPECT_EQ(row.near_best, 2);
  EXPECT_DOUBLE_EQ(row.spread_xx, 9.0 / 2);
  EXPECT_DOUBLE_EQ(row.spread_xy, 12.0 / 2);
  EXPECT_DOUBLE_EQ(row.spread_yy, 16.0 / 2);
  EXPECT_DOUBLE_EQ(row.confidence, 1.0);  // the rival place matches as well
  ASSERT_EQ(row.top_references.size(), 3u);
  EXPECT_EQ(row.top_references[0], row.reference);
  EXPECT_EQ(row.top_distances[0], row.top_distances[1]);
  EXPECT_LT(row.top_distances[1], row.top_distances[2]);
  EXPECT_FALSE(row.accepted);  // an uncalibrated map accepts nothing
  EXPECT_LT(localizer.threshold(), 0);
}

}  // namespace
}  // namespace seqmatchnet
