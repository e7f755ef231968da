#include "seqmatchnet/data/route/route_builder.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/data/io/format_text.h"

namespace seqmatchnet {

namespace {

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string frame_text(const std::vector<RouteFrame>& frames, size_t i) {
  return "frame " + std::to_string(i) + " ('" + frames[i].name + "')";
}

// The first candidate without a name / a time, or -1.
int64_t first_without_name(const std::vector<RouteFrame>& candidates) {
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].name.empty()) return static_cast<int64_t>(i);
  }
  return -1;
}
int64_t first_without_time(const std::vector<RouteFrame>& candidates) {
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!std::isfinite(candidates[i].t)) return static_cast<int64_t>(i);
  }
  return -1;
}

// Step 1 by name: each candidate with a fix of its file name, positioned there.
std::vector<RouteFrame> match_by_name(const std::vector<RouteFrame>& candidates, const GpsTrack& track,
                                      int64_t* dropped) {
  std::unordered_map<std::string, size_t> fix_of;
  for (size_t i = 0; i < track.fixes.size(); ++i) {
    if (track.fixes[i].image.empty()) continue;
    const std::string name = file_name(track.fixes[i].image);
    if (!fix_of.emplace(name, i).second) {
      throw UserError(track.source + ": image '" + name + "' has two fixes (expected one position per image)");
    }
  }
  std::vector<RouteFrame> frames;
  for (const RouteFrame& c : candidates) {
    const auto it = fix_of.find(file_name(c.name));
    if (it == fix_of.end()) {
      ++*dropped;
      continue;
    }
    const GpsFix& fix = track.fixes[it->second];
    RouteFrame f = c;
    f.easting = fix.easting;
    f.northing = fix.northing;
    if (!std::isfinite(f.t)) f.t = fix.t;
    frames.push_back(std::move(f));
  }
  return frames;
}

// Step 1 by time: positions interpolated between the fixes around each candidate's time.
std::vector<RouteFrame> match_by_time(const std::vector<RouteFrame>& candidates, const GpsTrack& track,
                                      int64_t* dropped) {
  const std::vector<GpsFix>& fixes = track.fixes;
  for (size_t i = 1; i < fixes.size(); ++i) {
    if (fixes[i].t < fixes[i - 1].t) {
      throw UserError(track.source + ": fix times are not in increasing order (fix " + std::to_string(i) + ")");
    }
  }
  std::vector<RouteFrame> frames;
  for (const RouteFrame& c : candidates) {
    if (c.t < fixes.front().t || c.t > fixes.back().t) {
      ++*dropped;
      continue;
    }
    // The first fix at or after the frame's time; the frame lies in (before, after].
    const auto after = std::lower_bound(fixes.begin(), fixes.end(), c.t,
                                        [](const GpsFix& f, double t) { return f.t < t; });
    RouteFrame f = c;
    if (after->t == c.t || after == fixes.begin()) {
      f.easting = after->easting;
      f.northing = after->northing;
    } else {
      const GpsFix& before = *(after - 1);
      const double w = (c.t - before.t) / (after->t - before.t);
      f.easting = before.easting + w * (after->easting - before.easting);
      f.northing = before.northing + w * (after->northing - before.northing);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

double distance(const RouteFrame& a, const RouteFrame& b) {
  return std::hypot(a.easting - b.easting, a.northing - b.northing);
}

// Step 2. A fix's position is a rounding of where the receiver was (decimal degrees in the log,
// then the projection), so frames that lie exactly M metres apart come out as 19.99999 m for
// M = 20 as often as 20.00001 m: without the tolerance, half of them would be dropped.
std::vector<RouteFrame> keep_every(std::vector<RouteFrame> frames, double metres, int64_t* dropped) {
  if (metres <= 0 || frames.empty()) return frames;
  std::vector<RouteFrame> kept;
  kept.push_back(std::move(frames.front()));
  for (size_t i = 1; i < frames.size(); ++i) {
    if (distance(frames[i], kept.back()) >= metres - kGpsRoundingMetres) {
      kept.push_back(std::move(frames[i]));
    } else {
      ++*dropped;
    }
  }
  return kept;
}

// Step 3.
std::vector<std::pair<int64_t, int64_t>> sequence_bounds(const std::vector<RouteFrame>& frames, const RouteOptions& o,
                                                         bool has_times) {
  const auto n = static_cast<int64_t>(frames.size());
  std::vector<std::pair<int64_t, int64_t>> bounds(static_cast<size_t>(n));
  int64_t start = 0;
  for (int64_t i = 1; i <= n; ++i) {
    bool breaks = i == n;
    if (!breaks) {
      const RouteFrame& previous = frames[static_cast<size_t>(i - 1)];
      const RouteFrame& current = frames[static_cast<size_t>(i)];
      breaks = (o.gap_seconds > 0 && has_times && current.t - previous.t > o.gap_seconds) ||
               (o.jump_metres > 0 && distance(previous, current) > o.jump_metres);
    }
    if (!breaks) continue;
    for (int64_t k = start; k < i; ++k) bounds[static_cast<size_t>(k)] = {start, i};
    start = i;
  }
  return bounds;
}

}  // namespace

void RouteOptions::check(const std::string& prefix) const {
  const auto nonnegative = [&](double v, const char* key, const char* what) {
    require(std::isfinite(v) && v >= 0, prefix, key, std::string(what) + " >= 0 (0 = off), got " + number_text(v));
  };
  nonnegative(every_metres, "every_metres", "a distance in metres");
  nonnegative(gap_seconds, "gap_seconds", "a time in seconds");
  nonnegative(jump_metres, "jump_metres", "a distance in metres");
}

BuiltRoute build_route(const std::vector<RouteFrame>& candidates, const GpsTrack& track, const RouteOptions& o) {
  o.check("route");
  if (!track.has_images && !track.has_times) {
    throw UserError(track.source + " has neither image names nor times to match frames by");
  }
  if (track.fixes.empty()) throw UserError(track.source + ": no fixes");
  if (candidates.empty()) throw UserError(track.source + ": no frames to place on the track");
  const int64_t unnamed = first_without_name(candidates), untimed = first_without_time(candidates);
  const bool by_name = track.has_images && unnamed < 0, by_time = track.has_times && untimed < 0;
  if (!by_name && !by_time) {
    std::string why;
    if (track.has_images) why = "the track has image names but " + frame_text(candidates, static_cast<size_t>(unnamed)) + " has no name";
    if (track.has_times) {
      why += (why.empty() ? "" : ", and ") + std::string("the track has times but ") +
             frame_text(candidates, static_cast<size_t>(untimed)) + " has none";
    }
    throw UserError(track.source + ": cannot match frames: " + why);
  }

  BuiltRoute route;
  route.matched_by_name = by_name;
  std::vector<RouteFrame> frames = by_name ? match_by_name(candidates, track, &route.dropped_unmatched)
                                           : match_by_time(candidates, track, &route.dropped_outside_track);
  if (frames.empty()) {
    throw UserError(track.source + ": none of the " + std::to_string(candidates.size()) +
                    " frames has a position on the track (" +
                    (by_name ? "no fix has their image names" : "their times are all outside the track's") + ")");
  }
  route.frames = keep_every(std::move(frames), o.every_metres, &route.dropped_spacing);
  route.has_times = first_without_time(route.frames) < 0;
  route.seq_bounds = sequence_bounds(route.frames, o, route.has_times);
  spdlog::info("{}: {} of {} frames kept, {} sequences (matched by {}; dropped: {} without a fix by name, {} outside "
               "the track's times, {} closer than {} m)",
               track.source, route.frames.size(), candidates.size(), sequence_count(route.seq_bounds),
               by_name ? "image name" : "time", route.dropped_unmatched, route.dropped_outside_track,
               route.dropped_spacing, o.every_metres);
  return route;
}

int64_t sequence_count(const std::vector<std::pair<int64_t, int64_t>>& seq_bounds) {
  int64_t n = 0;
  for (size_t i = 0; i < seq_bounds.size(); ++i) {
    if (seq_bounds[i].first == static_cast<int64_t>(i)) ++n;
  }
  return n;
}

}  // namespace seqmatchnet
