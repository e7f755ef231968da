#pragma once
// Velocity-tolerant sequence matching: the windows of one slope.
//
// Eq. 4 pairs query frame t of a window with reference frame t of a window: both traversals are
// assumed to move at the same speed (the L x L identity kernel, slope 1). When the query moves
// v times faster than the reference (v reference frames per query frame), its L frames pair
// with reference frames along a line of slope v instead. With a list of velocities, the
// sequence distance of a window pair is the minimum over the velocities of the mean frame
// distance along that slope (the paper's Sec. 6 "multiple velocity kernels").
//
// The exact rule (frames picked by rounding, never interpolated):
//   - query window: unchanged, frames q_s + t, t = 0..L-1 (oldest first), as data/windows.h;
//   - the t-th query frame pairs with reference frame s + round(v t), round half away from zero
//     (std::llround), so the reference span is round(v (L-1)) + 1 frames (L for v = 1; fewer,
//     with repeated frames, for v < 1);
//   - exhaustive and shortlist (centred windows): reference frame i's window starts at
//     s = i - round(v floor(L/2)), shifted inward (never truncated) when its span would cross
//     i's sequence bound: s = clamp(s, start_i, end_i - span). A velocity whose span is longer
//     than i's sequence gives +inf for i (that velocity does not fit there);
//   - online (trailing windows of w <= L frames): the newest frame pairs with the map frame e
//     being scored, so frame t of the window pairs with e - round(v (w-1)) + round(v t); a
//     window that would start before e's sequence takes the first end that fits, as today.
// With velocities [1.0] every window is today's, and every mode computes today's numbers by
// today's code path (tests/match/velocity_test.cc checks bitwise equality).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace seqmatchnet {

// The reference side of one slope.
struct SlopeWindow {
  double velocity = 1.0;
  std::vector<int64_t> offsets;  // [L] round(v t): reference frame of query frame t, from the window's first frame
  int64_t span = 0;              // offsets.back() + 1 reference frames covered
  int64_t lead = 0;              // round(v floor(L/2)): frames from the window's first frame to its centre

  // True when the offsets are 0..L-1: Eq. 4's own window (v = 1, or any v rounding the same).
  bool identity() const;
};

// The window of velocity `v` for sequences of `seq_len` frames.
SlopeWindow slope_window(double velocity, int64_t seq_len);

// The distinct windows of `velocities` (velocities rounding to the same offsets share one),
// in the order first given.
std::vector<SlopeWindow> slope_windows(const std::vector<double>& velocities, int64_t seq_len);

// seq_bounds [N, 2] int64 [start, end). Returns [N] int64 the first reference frame of frame i's
// centred window of this slope, clamp(i - lead, start_i, end_i - span), or -1 where the span
// does not fit in i's sequence. For an identity window this is window_starts() exactly.
torch::Tensor slope_window_starts(const torch::Tensor& seq_bounds, const SlopeWindow& window);

// Throws UserError("<prefix>.<key>: expected ...") unless `velocities` is a non-empty list of
// finite numbers > 0.
void check_velocities(const std::vector<double>& velocities, const std::string& prefix, const std::string& key);

}  // namespace seqmatchnet
