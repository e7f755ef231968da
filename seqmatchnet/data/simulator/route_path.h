#pragma once
// Route geometry of the simulator: where the route goes and where each traversal's frames are.
//
// Frames are identified by their arc length s along the route (what appearance depends on);
// positions are what the traversals report (what ground truth depends on).

#include <cstddef>  // size_t, used by common/matrix.h
#include <cstdint>
#include <vector>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/simulator/random.h"

namespace seqmatchnet::sim {

// A smooth random curve in UTM-like metres, parameterised by arc length. Its heading stays
// within ~60 degrees of a random base direction, so the route never crosses or revisits
// itself: points far apart along the route are far apart in space (at least half the arc
// length), and ground truth by position agrees with ground truth by place.
class Route {
 public:
  Route(double length, Rng& rng);

  double length() const { return length_; }

  // Position at arc length s (clamped to [0, length]), plus `lateral` metres to the left.
  void position(double s, double lateral, double& east, double& north) const;

 private:
  double length_;
  double step_;                          // metres between the dense samples below
  std::vector<double> east_, north_;     // dense samples of the curve
  std::vector<double> heading_;          // radians, at the same samples
};

// Arc lengths of the reference frames: 0, spacing, 2 * spacing, ...
std::vector<double> reference_arc_lengths(int64_t frames, double spacing);

// Frames of the query: floor((route_length - offset) / spacing) + 1, whatever the seed.
int64_t query_frame_count(double route_length, double spacing, double offset);

// The query's drive: query_frame_count() arc lengths from `offset` to the end of the route,
// the frame rate per metre varying smoothly (over tens of metres) within (1 +- speed_jitter)
// times its mean; and a smooth lateral offset in (-max_lateral, max_lateral) per frame.
struct QueryMotion {
  std::vector<double> arc_length;
  std::vector<double> lateral;
};
QueryMotion drive_query(double route_length, double spacing, double speed_jitter, double offset,
                        double max_lateral, Rng& rng);

// A query driven at a speed that differs from the reference's: query frame k + 1 lies
// spacing * v(s_k) metres after frame k, from `offset` to the end of the route, where v (reference
// frames per query frame) varies smoothly (over tens of metres) within [speed_min, speed_max].
// The frame count follows from the drive (fewer frames when faster); lateral offsets as above.
QueryMotion drive_query_at_speed(double route_length, double spacing, double speed_min, double speed_max,
                                 double offset, double max_lateral, Rng& rng);

// [N, 2] positions of frames at the given arc lengths and lateral offsets (empty = none).
Matrix<double> frame_positions(const Route& route, const std::vector<double>& arc_length,
                               const std::vector<double>& lateral);

// [N, 2] bounds splitting frames 0..N-1 into `count` contiguous, nearly equal sequences.
Matrix<int64_t> split_sequences(int64_t frames, int64_t count);

}  // namespace seqmatchnet::sim
