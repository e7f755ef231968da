#pragma once
// Sequence windows: the L frames a sequence centred on frame i is made of.
//
// As in the authors' release, the window of frame i is frames i - L/2 .. i + L - L/2 - 1, shifted
// inward (never truncated) when it would cross its sequence bound. Each window is identified by
// its first frame, its "start".

#include <torch/torch.h>

namespace seqmatchnet {

// [N, 2] int64 bounds of a traversal that is one continuous sequence: [0, N) for every frame.
torch::Tensor single_sequence_bounds(int64_t n);

// seq_bounds: [N, 2] int64 [start, end) per frame. Returns [N] int64 window starts
// s_i = clamp(i - L/2, start_i, end_i - L), or -1 for frames whose sequence is shorter than L
// (no window of length L fits there).
torch::Tensor window_starts(const torch::Tensor& seq_bounds, int64_t seq_len);

// [N] bool: the centred window of frame i lies inside its bound without shifting. Training uses
// only such frames, as the release drops frames whose window would cross a bound.
torch::Tensor centred_window_fits(const torch::Tensor& seq_bounds, int64_t seq_len);

// starts: [K] int64 window starts. Returns [K, L] int64 frame indices start + t, t = 0..L-1.
torch::Tensor window_frames(const torch::Tensor& starts, int64_t seq_len);

}  // namespace seqmatchnet
