// Frames placed on a track (data/route/route_builder.h): linear interpolation in time, frames
// outside the track, matching by image name, the every_metres spacing and sequence bounds.

#include "seqmatchnet/data/route/route_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <GeographicLib/UTMUPS.hpp>
#include <fmt/format.h>

#include "seqmatchnet/data/route/utm.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

GpsTrack timed_track(const std::vector<std::vector<double>>& t_e_n) {
  GpsTrack track;
  track.source = "track.csv";
  track.has_times = true;
  for (const auto& f : t_e_n) {
    GpsFix fix;
    fix.t = f[0];
    fix.easting = f[1];
    fix.northing = f[2];
    track.fixes.push_back(fix);
  }
  return track;
}

std::vector<RouteFrame> frames_at(const std::vector<double>& times) {
  std::vector<RouteFrame> frames;
  for (size_t i = 0; i < times.size(); ++i) {
    RouteFrame f;
    f.file = "img/" + std::to_string(i) + ".jpg";
    f.name = f.file;
    f.t = times[i];
    frames.push_back(f);
  }
  return frames;
}

// A straight track east along y = 0: fixes at `eastings`, one second apart.
GpsTrack straight_track(const std::vector<double>& eastings) {
  std::vector<std::vector<double>> fixes;
  for (size_t i = 0; i < eastings.size(); ++i) fixes.push_back({static_cast<double>(i), eastings[i], 0});
  return timed_track(fixes);
}

TEST(RouteBuilder, InterpolatesPositionsLinearlyInTime) {
  const GpsTrack track = timed_track({{10, 100, 200}, {12, 104, 190}, {20, 104, 150}});
  const BuiltRoute route = build_route(frames_at({10, 11, 12, 13, 20}), track, {});
  ASSERT_EQ(route.frames.size(), 5u);
  EXPECT_FALSE(route.matched_by_name);
  const double expected[5][2] = {{100, 200}, {102, 195}, {104, 190}, {104, 185}, {104, 150}};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(route.frames[i].easting, expected[i][0]) << i;
    EXPECT_EQ(route.frames[i].northing, expected[i][1]) << i;
  }
  EXPECT_EQ(route.frames[1].t, 11.0);
  EXPECT_EQ(route.frames[1].file, "img/1.jpg");
  EXPECT_TRUE(route.has_times);
  EXPECT_EQ(route.dropped_outside_track, 0);
  // One sequence without gap or jump limits.
  for (const auto& b : route.seq_bounds) EXPECT_EQ(b, std::make_pair(int64_t{0}, int64_t{5}));
}

TEST(RouteBuilder, FramesOutsideTheTrackAreDroppedAndCounted) {
  const GpsTrack track = timed_track({{10, 0, 0}, {20, 10, 0}});
  const BuiltRoute route = build_route(frames_at({5, 9.99, 10, 15, 20, 20.01, 30}), track, {});
  ASSERT_EQ(route.frames.size(), 3u);
  EXPECT_EQ(route.frames[0].file, "img/2.jpg");
  EXPECT_EQ(route.frames[1].easting, 5.0);
  EXPECT_EQ(route.frames[2].file, "img/4.jpg");
  EXPECT_EQ(route.dropped_outside_track, 4);
  EXPECT_EQ(route.dropped_unmatched, 0);
  EXPECT_EQ(error_of([&] { build_route(frames_at({1, 2}), track, {}); }),
            "track.csv: none of the 2 frames has a position on the track (their times are all outside the track's)");
}

TEST(RouteBuilder, MatchesByImageNameWhenTheTrackHasNames) {
  GpsTrack track;
  track.source = "drive.csv";
  track.has_images = true;
  track.has_times = true;
  for (const auto& [image, e, t] : std::vector<std::tuple<std::string, double, double>>{
           {"a.jpg", 1, 100}, {"sub/b.jpg", 2, 101}, {"", 99, 102}, {"c.jpg", 3, 103}}) {
    GpsFix fix;
    fix.image = image;
    fix.easting = e;
    fix.northing = -e;
    fix.t = t;
    track.fixes.push_back(fix);
  }
  std::vector<RouteFrame> candidates;
  for (const char* name : {"frames/c.jpg", "frames/x.jpg", "frames/a.jpg", "b.jpg"}) {
    RouteFrame f;
    f.name = name;
    f.file = std::string("/data/") + name;
    candidates.push_back(f);
  }
  candidates[3].t = 55;  // its own time is kept
  const BuiltRoute route = build_route(candidates, track, {});
  EXPECT_TRUE(route.matched_by_name);
  ASSERT_EQ(route.frames.size(), 3u);
  EXPECT_EQ(route.dropped_unmatched, 1);
  EXPECT_EQ(route.frames[0].name, "frames/c.jpg");
  EXPECT_EQ(route.frames[0].easting, 3.0);
  EXPECT_EQ(route.frames[0].northing, -3.0);
  EXPECT_EQ(route.frames[0].t, 103.0);  // the fix's time
  EXPECT_EQ(route.frames[1].easting, 1.0);
  EXPECT_EQ(route.frames[2].easting, 2.0);
  EXPECT_EQ(route.frames[2].t, 55.0);
  EXPECT_TRUE(route.has_times);

  GpsFix twice;
  twice.image = "other/a.jpg";
  track.fixes.push_back(twice);
  EXPECT_EQ(error_of([&] { build_route(candidates, track, {}); }),
            "drive.csv: image 'a.jpg' has two fixes (expected one position per image)");
}

TEST(RouteBuilder, NeitherNamesNorTimesIsAnError) {
  GpsTrack track;
  track.source = "xy.csv";
  GpsFix fix;
  track.fixes.push_back(fix);
  EXPECT_EQ(error_of([&] { build_route(frames_at({1}), track, {}); }),
            "xy.csv has neither image names nor times to match frames by");
  GpsTrack timed = timed_track({{0, 0, 0}, {1, 1, 0}});
  std::vector<RouteFrame> untimed = frames_at({0.5, NAN});
  EXPECT_EQ(error_of([&] { build_route(untimed, timed, {}); }),
            "track.csv: cannot match frames: the track has times but frame 1 ('img/1.jpg') has none");
}

TEST(RouteBuilder, EveryMetresKeepsFramesAtLeastThatFarFromTheLastKept) {
  // Frames at these eastings (one per fix time): with 2 m, keep 0, 2.0 (exactly 2), 4.5, 7, 9.
  const std::vector<double> eastings = {0, 0.5, 1.9, 2.0, 3.0, 3.9, 4.5, 5.0, 6.4, 7.0, 8.9, 9.0};
  std::vector<double> times;
  for (size_t i = 0; i < eastings.size(); ++i) times.push_back(static_cast<double>(i));
  RouteOptions o;
  o.every_metres = 2;
  const BuiltRoute route = build_route(frames_at(times), straight_track(eastings), o);
  std::vector<std::string> kept;
  for (const RouteFrame& f : route.frames) kept.push_back(f.file);
  EXPECT_EQ(kept, (std::vector<std::string>{"img/0.jpg", "img/3.jpg", "img/6.jpg", "img/9.jpg", "img/11.jpg"}));
  EXPECT_EQ(route.dropped_spacing, 7);
}

TEST(RouteBuilder, EveryMetresKeepsEverySecondFixOfATrackLoggedAtHalfThatSpacing) {
  // 300 fixes exactly 10 m apart going north (2 Hz, 20 m/s), logged as a receiver logs them: decimal
  // degrees to 9 places, projected back to UTM. Rounding puts some kept pairs a hair under 20 m.
  GpsTrack track;
  track.source = "drive.csv";
  track.has_times = true;
  std::vector<double> times;
  for (int i = 0; i < 300; ++i) {
    double lat = 0, lon = 0;
    GeographicLib::UTMUPS::Reverse(32, true, 600000.0, 7000000.0 + 10.0 * i, lat, lon);
    const UtmPosition p = to_utm(std::stod(fmt::format("{:.9f}", lat)), std::stod(fmt::format("{:.9f}", lon)), 32);
    GpsFix fix;
    fix.t = 0.5 * i;
    fix.easting = p.easting;
    fix.northing = p.northing;
    track.fixes.push_back(fix);
    times.push_back(fix.t);
  }
  int under = 0;
  for (int i = 2; i < 300; i += 2) {
    const GpsFix& a = track.fixes[static_cast<size_t>(i - 2)];
    const GpsFix& b = track.fixes[static_cast<size_t>(i)];
    under += std::hypot(b.easting - a.easting, b.northing - a.northing) < 20.0 ? 1 : 0;
  }
  ASSERT_GT(under, 0) << "no pair of fixes 20 m apart came out shorter: the case is not exercised";
  RouteOptions o;
  o.every_metres = 20;
  const BuiltRoute route = build_route(frames_at(times), track, o);
  ASSERT_EQ(route.frames.size(), 150u);
  for (size_t k = 0; k < route.frames.size(); ++k) EXPECT_EQ(route.frames[k].file, "img/" + std::to_string(2 * k) + ".jpg");
  EXPECT_EQ(route.dropped_spacing, 150);
}

TEST(RouteBuilder, SequencesBreakAtTimeGapsAndJumps) {
  // Times 0 1 2 | 10 11 (gap 8 s) | 12 (jump 50 m) 13.
  const GpsTrack track = timed_track({{0, 0, 0}, {11, 11, 0}, {11.5, 61, 0}, {13, 62.5, 0}});
  RouteOptions o;
  o.gap_seconds = 5;
  o.jump_metres = 20;
  const BuiltRoute route = build_route(frames_at({0, 1, 2, 10, 11, 12, 13}), track, o);
  const std::vector<std::pair<int64_t, int64_t>> expected = {{0, 3}, {0, 3}, {0, 3}, {3, 5}, {3, 5}, {5, 7}, {5, 7}};
  EXPECT_EQ(route.seq_bounds, expected);
  EXPECT_EQ(sequence_count(route.seq_bounds), 3);

  // Gap only / jump only / neither.
  RouteOptions gap_only;
  gap_only.gap_seconds = 5;
  EXPECT_EQ(sequence_count(build_route(frames_at({0, 1, 2, 10, 11, 12, 13}), track, gap_only).seq_bounds), 2);
  RouteOptions jump_only;
  jump_only.jump_metres = 20;
  const BuiltRoute jumps = build_route(frames_at({0, 1, 2, 10, 11, 12, 13}), track, jump_only);
  EXPECT_EQ(jumps.seq_bounds[4], std::make_pair(int64_t{0}, int64_t{5}));
  EXPECT_EQ(jumps.seq_bounds[5], std::make_pair(int64_t{5}, int64_t{7}));
}

TEST(RouteBuilder, OptionsAreChecked) {
  RouteOptions o;
  o.every_metres = -1;
  EXPECT_EQ(error_of([&] { o.check("route"); }), "route.every_metres: expected a distance in metres >= 0 (0 = off), got -1");
  o.every_metres = 0;
  o.gap_seconds = NAN;
  EXPECT_TRUE(contains(error_of([&] { o.check("route"); }), "route.gap_seconds: expected a time in seconds >= 0"));
}

}  // namespace
}  // namespace seqmatchnet
