#pragma once
// A traversal's frames with positions: camera frames (images, or a video's frames) matched to a
// GPS track (gps_track.h), thinned to a spacing, and cut into sequences where the log breaks.
//
//   std::vector<RouteFrame> candidates = ...;            // file, name, maybe a time
//   RouteOptions o;
//   o.every_metres = 2;                                   // the authors' "subsampled-2m"
//   o.gap_seconds = 5;
//   BuiltRoute route = build_route(candidates, track, o);
//   // route.frames: the kept frames with positions; route.seq_bounds: [start, end) per frame
//
// The steps, in order:
//   1. positions. By name when the track's fixes carry image names and every candidate has a
//      name: the fix whose image has the candidate's file name (both compared without folders);
//      candidates without a fix are dropped (dropped_unmatched); a candidate without a time gets
//      the fix's. Otherwise by time: the easting / northing interpolated linearly between the two
//      fixes around the frame's time; frames before the first or after the last fix are dropped
//      (dropped_outside_track).
//   2. every_metres: the first frame kept, then a frame only when it is at least every_metres
//      (Euclidean, in metres, less kGpsRoundingMetres) from the last frame kept
//      (dropped_spacing); the authors' "subsampled-2m" Oxford files were made this way with 2 m.
//   3. sequences: a new one starts where the time to the previous kept frame exceeds gap_seconds
//      or the distance to it exceeds jump_metres (a GPS dropout, a break in the log).

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/data/route/gps_track.h"

namespace seqmatchnet {

// What a position's rounding may take off a distance (the log's decimal degrees, the projection):
// a frame every_metres less this from the last one kept counts as every_metres away.
constexpr double kGpsRoundingMetres = 0.001;

struct RouteOptions {
  double every_metres = 0;  // keep a frame only this far from the last one kept; 0 = keep every frame
  double gap_seconds = 0;   // a time gap above this starts a new sequence; 0 = off (also off without times)
  double jump_metres = 0;   // a distance above this between kept frames starts a new sequence; 0 = off

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("every_metres", every_metres);
    v("gap_seconds", gap_seconds);
    v("jump_metres", jump_metres);
  }
  // Throws UserError("<prefix>.every_metres: expected a distance in metres >= 0 (0 = off), got
  // -1") for a negative or non-finite value of any field.
  void check(const std::string& prefix) const;
};

// One camera frame: a candidate before matching, a kept frame after.
struct RouteFrame {
  std::string file;  // the image file ("" for a video frame that has none yet)
  std::string name;  // what identifies it: the image's path as listed, or "video.mp4#120"
  int64_t video_frame = -1;  // a video's frame: its number in the video (0-based); -1 otherwise
  double t = std::numeric_limits<double>::quiet_NaN();  // seconds on the track's clock; NaN if unknown
  double easting = 0, northing = 0;                     // metres; set by build_route
};

struct BuiltRoute {
  std::vector<RouteFrame> frames;                       // kept, in the candidates' order
  std::vector<std::pair<int64_t, int64_t>> seq_bounds;  // per frame: its sequence's [start, end)
  int64_t dropped_unmatched = 0;      // by name: no fix for the frame's image
  int64_t dropped_outside_track = 0;  // by time: before the first or after the last fix
  int64_t dropped_spacing = 0;        // closer than every_metres to the last frame kept
  bool has_times = false;             // every kept frame has a time
  bool matched_by_name = false;       // step 1 matched by image name (false: by time)
};

// The steps above. UserError (one line, naming track.source):
//   "<source> has neither image names nor times to match frames by"
//   "<source>: cannot match frames: the track has times but frame 3 ('a.jpg') has none" (and the
//   like for names: each way the track allows, and the first candidate that lacks it)
//   "<source>: image 'a.jpg' has two fixes (expected one position per image)"
//   "<source>: fix times are not in increasing order (fix 7)"
//   "<source>: no frames to place on the track"
//   "<source>: none of the 120 frames has a position on the track (their times are all outside the track's)"
// and RouteOptions::check's errors with the prefix "route".
BuiltRoute build_route(const std::vector<RouteFrame>& candidates, const GpsTrack& track, const RouteOptions& o);

// How many sequences `seq_bounds` holds (the number of distinct starts).
int64_t sequence_count(const std::vector<std::pair<int64_t, int64_t>>& seq_bounds);

}  // namespace seqmatchnet
