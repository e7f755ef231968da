#pragma once
// A picture of the distance matrices over a stretch of the route: single-frame distances (left)
// and sequence distances at L (right), side by side, with the ground truth (reference frames
// within the evaluation radius of each query) as dots and each query's retrieved top-1 as
// crosses. A wrong cross off the dotted band is a false match; the sequence panel shows how
// matching L frames sharpens the band and removes them.
//
//   MatrixFigureOptions options;
//   options.seq_len = 5;
//   options.start = 100;           // query frames 100..399 of the split
//   options.eval_radius = 4;
//   const MatrixFigure figure = matrix_figure(model, split, options, torch::kCPU);
//   write_matrix_figure("distance_matrix.png", figure, "demo test, trained");

#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {

struct MatrixFigureOptions {
  int64_t seq_len = 5;       // L of the sequence panel
  int64_t start = 0;         // first query frame of the stretch (index into the split's query traversal)
  int64_t frames = 300;      // query frames in the stretch (fewer where the traversal ends)
  int64_t margin = 20;       // reference frames shown before and after those nearest to the stretch
  double eval_radius = 10;   // ground truth: reference frames within this radius of the query
};

// One panel's content, in panel cells: column = query frame - query_begin, row = reference
// frame - reference_begin.
struct MatrixPanelData {
  Matrix<float> distances;                              // [rows, columns]; +inf where no window fits
  std::vector<std::pair<double, double>> retrieved;     // (column, row) of each top-1 inside the rows shown
  int64_t correct = 0;                                  // queries whose top-1 is within eval_radius
  int64_t evaluated = 0;                                // queries with a window and a true match
};

struct MatrixFigure {
  int64_t seq_len = 1;
  int64_t query_begin = 0, query_end = 0;          // query frames [begin, end) of the split
  int64_t reference_begin = 0, reference_end = 0;  // reference frames shown
  std::vector<std::pair<double, double>> truth;    // (column, row) of every true match shown
  MatrixPanelData single;                          // L = 1, centre frames
  MatrixPanelData sequence;                        // L = seq_len (Eq. 4, border windows as in evaluation)
};

// Computes both panels for `split` after `model` (raw, L2-normalised descriptors when empty).
// The reference rows shown span the nearest reference frames (by position) of all query frames
// in the stretch, plus `margin` frames on each side (a route that revisits a place widens them). Retrieval
// (top-1) is over the whole reference traversal of the split, as in evaluation. Throws
// UserError when `start` is outside the query traversal or `frames` < 1.
MatrixFigure matrix_figure(FrameEncoder model, const SplitData& split, const MatrixFigureOptions& options,
                           const torch::Device& device);

// Writes the two panels side by side. Their titles say which distance, which L, and the share of
// correct top-1 matches; `title` (e.g. "demo test, trained") goes under the query axis.
void write_matrix_figure(const std::string& path, const MatrixFigure& figure, const std::string& title,
                         plot::Size size = {1500, 640});

}  // namespace seqmatchnet
