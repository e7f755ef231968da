#pragma once
// Heat maps of a distance matrix (rows = reference frames, columns = query frames) with a colour
// bar, and marker sets on top such as the ground-truth match and the retrieved match of each
// query. One panel per file, or several side by side (single-frame vs sequence distances).
//
//   plot::MatrixImageOptions options;
//   options.title = "Sequence distance";
//   options.markers = {{"ground truth", truth_points, plot::MarkerStyle::kDot},
//                      {"retrieved", retrieved_points, plot::MarkerStyle::kCross}};
//   plot::write_matrix_image("distances.png", distances, options);

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {
namespace plot {

enum class ColourMap {
  kViridis,  // dark blue-purple (low) to yellow (high): perceptually uniform, colour-blind safe
  kGrey,     // black (low) to white (high)
};

enum class MarkerStyle { kDot, kCross, kCircle };

// Points drawn over the image, one legend entry per set.
struct MarkerSet {
  std::string name;                               // legend text; empty = no legend entry
  std::vector<std::pair<double, double>> points;  // (column, row) in matrix cells, e.g. (query, reference)
  MarkerStyle style = MarkerStyle::kDot;
  double size = 1.0;  // relative to the default: smaller for thousands of points
  // Colour of the markers; default: red for the first set, then magenta, orange, cyan (chosen to
  // stand out on both ends of viridis and on the white legend).
  std::optional<int> colour;  // a colour map 0 index (see figure.h)
};

struct MatrixImageOptions {
  std::string title;
  std::string x_label = "query frame";
  std::string y_label = "reference frame";
  std::string value_label = "distance";  // the label of the colour bar
  ColourMap colour_map = ColourMap::kViridis;
  // The values mapped to the ends of the colour map; default: the finite minimum and maximum.
  // Cells outside the range get the end colours; cells that are not finite (e.g. +inf where a
  // frame has no sequence window) are left white.
  std::optional<std::pair<double, double>> value_range;
  bool row_zero_at_top = true;  // row 0 at the top, as the matrix is printed (else at the bottom)
  std::vector<MarkerSet> markers;
};

// A matrix to draw, not owned: it must outlive the call.
struct MatrixPanel {
  const Matrix<float>* matrix = nullptr;
  MatrixImageOptions options;
};

// Writes one heat map of `matrix` to `path` (.png or .svg, see figure.h), 760 x 640 pixels by
// default. Matrices larger than the image are reduced by taking the minimum of each block of
// cells, so that a thin band of low distances stays visible.
// Throws UserError naming `path` when the matrix is empty, has no finite value, the value range
// is empty, or a marker lies outside the matrix; and for the reasons of write_figure.
void write_matrix_image(const std::string& path, const Matrix<float>& matrix, const MatrixImageOptions& options = {},
                        Size size = {760, 640});

// Writes the panels side by side, left to right, into one file (1500 x 640 pixels by default);
// each panel has its own colour bar and legend. Throws as write_matrix_image, and when there
// are no panels or a panel has no matrix.
void write_matrix_panels(const std::string& path, const std::vector<MatrixPanel>& panels, Size size = {1500, 640});

}  // namespace plot
}  // namespace seqmatchnet
