#pragma once
// Online localisation, the paper's test-time mode: query frames arrive one at a time and each is
// localised at once against a fixed map of reference frames.
//
// The query sequence is the newest frame and the L - 1 before it (a trailing window: the robot
// cannot wait for future frames), and a reference frame e is scored by the window of L map
// frames that ends at e, aligned frame by frame: d(e) = 1/L sum_l ||q_{t-l} - r_{e-l}||.
// Each new frame costs one matrix-vector product over the map (its distances to every map
// frame, kept for the next L - 1 frames) plus L passes over an N-vector; the distances of the
// older frames are never recomputed. Until L frames have arrived after a reset, the window is
// as long as what has arrived. Map frames whose window would cross a sequence bound of the map
// take the score of the nearest window that fits (the release's border rule); frames in a map
// sequence shorter than the window get +inf.
//
// With several velocities (velocity.h), frame t of a w-frame window (oldest first) pairs with map
// frame e - round(v (w-1)) + round(v t) instead, and the score is the minimum over the
// velocities: each velocity pairs the same L query frames with other map frames, so it costs L
// more passes over the N-vector and no further product. The border rule is the same with the
// slope's span round(v (w-1)) + 1 in place of w.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace seqmatchnet {

struct OnlineMatch {
  torch::Tensor indices;    // [K] int64 map frames aligned with the newest query frame, best first
  torch::Tensor distances;  // [K] float sequence distances, ascending
  int64_t window = 0;       // query frames in the window used (min(L, frames since reset))
};

class OnlineLocalizer {
 public:
  // map: [N, D] float, L2-normalised (already through the model); map_bounds: [N, 2] int64
  // [start, end) of the map sequence holding each frame. Both stay on their device.
  // velocities: reference frames per query frame (finite, > 0); [1.0] = the diagonal.
  OnlineLocalizer(torch::Tensor map, const torch::Tensor& map_bounds, int64_t seq_len,
                  const std::vector<double>& velocities = {1.0});

  // Adds the newest query frame ([D], L2-normalised, on the map's device) and returns the K
  // best map frames for the query sequence ending at it.
  OnlineMatch localize(const torch::Tensor& frame, int64_t k);

  // The query starts a new sequence: forget the frames seen so far.
  void reset() { seen_ = 0; }

  // Scores of every map frame for the current window ([N] float); valid after localize().
  const torch::Tensor& scores() const { return scores_; }

  int64_t seq_len() const { return seq_len_; }
  int64_t map_size() const { return map_.size(0); }

 private:
  torch::Tensor map_;
  int64_t seq_len_;
  torch::Tensor history_;               // [L, N] frame distances of the last L query frames (ring)
  int64_t seen_ = 0;                    // query frames since the last reset
  // One slope at one window length w: how far back the map frame of each query age lies, and
  // the border rule for its span.
  struct Trail {
    std::vector<int64_t> shift;  // [w] map frames back from e for the query frame of age l
    torch::Tensor source;        // [N] int64 map frame whose window score e takes
    torch::Tensor no_fit;        // [N] bool, frames in a map sequence shorter than the span
  };
  std::vector<std::vector<Trail>> trails_;  // [w - 1][distinct slope]
  torch::Tensor scores_;
};

}  // namespace seqmatchnet
