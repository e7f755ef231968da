#pragma once
// One traversal of a route: per-frame descriptors, positions and sequence bounds.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/common/matrix.h"

namespace seqmatchnet {

struct Traversal {
  std::string name;           // for messages: "reference", "query", or a file name
  torch::Tensor descriptors;  // [N, D] float32 (as read; the model L2-normalises)
  torch::Tensor positions;    // [N, P] float64, P in 1..3: frame index or UTM metres
  torch::Tensor seq_bounds;   // [N, 2] int64: [start, end) of the disjoint sequence holding frame i
  // [N, H, W, C] uint8, C 1 (grey) or 3 (RGB): the frames themselves, for image models
  // (model/frame_encoder.h); undefined when the traversal was given as descriptors only.
  torch::Tensor pixels;

  bool has_pixels() const { return pixels.defined(); }

  int64_t size() const { return descriptors.size(0); }
  int64_t dim() const { return descriptors.size(1); }

  // Frames [begin, end) as a traversal of their own: bounds are clipped to the range and made
  // relative to `begin`, so that no window of the slice reaches outside it.
  Traversal slice(int64_t begin, int64_t end) const;

  // The frames of several [begin, end) ranges, in the order given, as one traversal: each range
  // is sliced as above and its bounds shifted to where it lands, so a sequence bound separates
  // consecutive ranges (a window never spans the gap between them) and the traversal's own
  // bounds still hold inside each range. One range is the same as slice(begin, end).
  Traversal slice(const std::vector<std::pair<int64_t, int64_t>>& ranges) const;

  // Each frame dropped with probability `fraction` (a fixed function of `seed`), the rest kept
  // in order with their descriptors and positions: a traversal driven faster, or with frames
  // lost, along the same ground truth. The kept frames of one sequence form one sequence.
  // fraction 0 returns the traversal unchanged.
  Traversal drop_frames(double fraction, uint64_t seed) const;
};

// Builds a traversal from plain matrices. `seq_bounds` may be empty (one continuous sequence).
// Checks that the row counts agree and that every bound holds its own frame; throws UserError
// naming `name` otherwise.
Traversal make_traversal(const std::string& name, const Matrix<float>& descriptors,
                         const Matrix<double>& positions, const Matrix<int64_t>& seq_bounds);

// The same with descriptors already in an [N, D] float32 tensor, which the traversal keeps as
// it is (no copy): how files read by data/io/tensor_io.h become a traversal.
Traversal make_traversal(const std::string& name, torch::Tensor descriptors, const Matrix<double>& positions,
                         const Matrix<int64_t>& seq_bounds);

// Inverse of make_traversal for writing files: [N, D] float32 / [N, P] float64 / [N, 2] int64.
Matrix<float> to_float_matrix(const torch::Tensor& t);
Matrix<double> to_double_matrix(const torch::Tensor& t);
Matrix<int64_t> to_int64_matrix(const torch::Tensor& t);

}  // namespace seqmatchnet
