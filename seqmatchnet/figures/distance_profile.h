#pragma once
// The paper's Figure 2: query-negative distance profiles for single-frame and sequence-based
// negative mining.
//
// For every query frame of a split whose centred window of L frames fits (up to max_queries of
// them, evenly spaced), its `negatives` hardest negatives are mined twice:
//   (a) single-frame: nearest under the distance of the centre frames alone;
//   (b) sequence:     nearest under the sequence distance (paper Eq. 3, the mean of the L
//                     order-aligned frame distances);
// among the reference frames whose centred window fits and whose position is farther than
// `negative_radius` from the query's (data.radius.train_negative). Then, per position t in the
// window (t = -L/2 .. L - L/2 - 1, t = 0 the centre), the single-frame distance between query
// frame q + t and negative frame n + t is averaged over all queries and their negatives.
//
// Single-frame mining picks negatives that look alike only at t = 0: a V, low at the centre
// and high elsewhere. Sequence mining picks negatives alike over the whole window: a flatter
// profile (higher at the centre, lower around it).
//
//   DistanceProfileOptions options;
//   options.seq_len = 5;
//   options.negative_radius = 20;
//   const DistanceProfile p = distance_profile(model, split, options, torch::kCPU);
//   write_distance_profile("distance_profile.png", p, "demo, trained");

#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {

struct DistanceProfileOptions {
  int64_t seq_len = 5;           // L (>= 1)
  int64_t negatives = 50;        // hard negatives per query and mining metric (the paper: 50)
  double negative_radius = 40;   // negatives are reference frames farther than this (position units)
  int64_t max_queries = 2000;    // at most this many queries, evenly spaced over those that fit
};

struct DistanceProfile {
  int64_t seq_len = 1;
  std::vector<int64_t> offsets;   // t = -L/2 .. L - L/2 - 1
  std::vector<double> single;     // [L] mean d(q+t, n+t) over single-frame-mined (query, negative) pairs
  std::vector<double> sequence;   // [L] likewise for sequence-mined pairs
  int64_t num_queries = 0;  // queries used (each with at least one negative)
  int64_t num_pairs = 0;    // (query, negative) pairs averaged, per metric: min(negatives, candidates) per query

  // The value at t = 0 (the centre frame) and max - min over t, of either profile.
  static double centre(const std::vector<double>& profile, const std::vector<int64_t>& offsets);
  static double spread(const std::vector<double>& profile);
};

// Computes both profiles for `split` after `model` (the raw, L2-normalised descriptors when
// `model` is empty) on `device`. Distances come from frame_distance_matrix (one product per t)
// and sequence_distance_columns (Eq. 4 for the chosen queries), no per-query loop. Throws
// UserError when no query's centred window fits, or no query has a negative.
DistanceProfile distance_profile(FrameEncoder model, const SplitData& split,
                                 const DistanceProfileOptions& options, const torch::Device& device);

// Plots both profiles against t (sequence mining blue, single-frame mining orange, as in the
// paper). `title` starts the figure title; the counts go in the t axis label. Throws as
// plot::write_line_plot.
void write_distance_profile(const std::string& path, const DistanceProfile& profile, const std::string& title,
                            plot::Size size = {});

}  // namespace seqmatchnet
