#pragma once
// Tracking's search: the trailing-window sequence distance of a few map frames only, those near
// where the robot is expected, at a cost that does not depend on the map's size.
//
// The arithmetic is the OnlineLocalizer's (match/online_localizer.h) restricted to map frames
// [lo, hi): a map frame e is scored by the window of the last w query frames, frame t - l paired
// with map frame src(e) - shift_l of each velocity's slope, d(e) = 1/w sum_l ||q_{t-l} - r||
// summed newest first, the minimum over the slopes; src(e) is e, or the first frame of e's map
// sequence where the window fits (the release's border rule), and e gets +inf when its sequence is
// shorter than the slope's span. Unlike the OnlineLocalizer it keeps no distance rows: each call
// computes the w x S frame distances its windows read (S = hi - lo plus the slopes' reach back),
// one [w, D'] x [D', S] product (on the calling thread). The scores equal the OnlineLocalizer's
// on the same frames up to the rounding of that product (tests/localize/localizer_test.cc).

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace seqmatchnet {

class TrackScorer {
 public:
  // map: [N, D'] float32, L2-normalised rows, contiguous on the CPU; map_bounds: [N, 2] int64 [start, end);
  // velocities: map frames per query frame (finite, > 0), as the OnlineLocalizer's.
  TrackScorer(torch::Tensor map, const torch::Tensor& map_bounds, int64_t seq_len, const std::vector<double>& velocities);

  // recent: [w, D'] float32, the last w query frames, newest first (1 <= w <= seq_len), L2-normalised.
  // Returns [hi - lo] float32: the scores of map frames lo..hi-1 (0 <= lo < hi <= N).
  torch::Tensor scores(const torch::Tensor& recent, int64_t lo, int64_t hi) const;

  // Map frames a call for [lo, hi) reads at most beyond it: the longest slope's reach back.
  int64_t reach() const { return reach_; }

 private:
  torch::Tensor map_;
  torch::Tensor bounds_;  // [N, 2] int64, contiguous on the CPU
  int64_t seq_len_;
  int64_t reach_ = 0;
  // shifts_[w - 1][slope][l]: map frames back from src(e) for the query frame of age l.
  std::vector<std::vector<std::vector<int64_t>>> shifts_;
};

}  // namespace seqmatchnet
