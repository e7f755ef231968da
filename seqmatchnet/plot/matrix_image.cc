#include "seqmatchnet/plot/matrix_image.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/plot/legend.h"

namespace seqmatchnet {
namespace plot {
namespace {

constexpr int64_t kMaxCells = 1000;  // per side; more than the pixels of any sensible panel

void set_colour_map(plstream& pls, ColourMap map) {
  // Viridis (matplotlib) at nine evenly spaced points.
  static const PLFLT viridis[9][3] = {{68, 1, 84},    {71, 44, 122}, {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                                      {39, 173, 129}, {92, 200, 99}, {170, 220, 50}, {253, 231, 37}};
  static const PLFLT grey[2][3] = {{0, 0, 0}, {255, 255, 255}};
  const int n = map == ColourMap::kViridis ? 9 : 2;
  PLFLT position[9], r[9], g[9], b[9];
  for (int i = 0; i < n; ++i) {
    const PLFLT* c = map == ColourMap::kViridis ? viridis[i] : grey[i];
    position[i] = static_cast<PLFLT>(i) / (n - 1);
    r[i] = c[0] / 255;
    g[i] = c[1] / 255;
    b[i] = c[2] / 255;
  }
  pls.scmap1n(256);
  pls.scmap1l(true, n, position, r, g, b, nullptr);
}

int default_marker_colour(size_t set) {
  const int colours[4] = {series_colour(3), kMagenta, series_colour(1), series_colour(7)};  // red, magenta, ...
  return colours[set % 4];
}

const char* glyph(MarkerStyle style) {
  switch (style) {
    case MarkerStyle::kDot: return "●";
    case MarkerStyle::kCross: return "×";
    case MarkerStyle::kCircle: return "○";
  }
  return "●";
}

double glyph_scale(MarkerStyle style) { return style == MarkerStyle::kCross ? 1.0 : 0.6; }

// The finite value range of `m`, or the options' range; checked.
std::pair<double, double> value_range(const std::string& path, const Matrix<float>& m, const MatrixImageOptions& o) {
  if (m.empty()) throw UserError(path + ": nothing to plot, the matrix is empty");
  double low = HUGE_VAL, high = -HUGE_VAL;
  for (float v : m.values) {
    if (!std::isfinite(v)) continue;
    low = std::min(low, static_cast<double>(v));
    high = std::max(high, static_cast<double>(v));
  }
  if (low > high) throw UserError(path + ": nothing to plot, the matrix has no finite value");
  if (o.value_range) {
    if (!(o.value_range->first < o.value_range->second)) throw UserError(path + ": value range must have low < high");
    return *o.value_range;
  }
  if (low == high) return {low - 0.5, high + 0.5};
  return {low, high};
}

void check_markers(const std::string& path, const Matrix<float>& m, const MatrixImageOptions& o) {
  for (const MarkerSet& set : o.markers) {
    for (const auto& [col, row] : set.points) {
      if (!(col >= -0.5 && col <= m.cols - 0.5 && row >= -0.5 && row <= m.rows - 0.5)) {
        throw UserError(path + ": marker '" + set.name + "' at (column " + std::to_string(col) + ", row " +
                        std::to_string(row) + ") lies outside the " + std::to_string(m.rows) + "x" +
                        std::to_string(m.cols) + " matrix");
      }
    }
  }
}

// The image as PLplot wants it, data[x = column][y = row], each cell the minimum of a block of
// matrix cells when the matrix has more than kMaxCells on a side. Cells that are not finite get
// `blank`, a value outside the colour range, which PLplot leaves undrawn.
std::vector<std::vector<PLFLT>> image_of(const Matrix<float>& m, double low, double high, double blank) {
  const int64_t block_rows = (m.rows + kMaxCells - 1) / kMaxCells, block_cols = (m.cols + kMaxCells - 1) / kMaxCells;
  const int64_t nx = (m.cols + block_cols - 1) / block_cols, ny = (m.rows + block_rows - 1) / block_rows;
  std::vector<std::vector<PLFLT>> image(nx, std::vector<PLFLT>(ny, HUGE_VAL));
  for (int64_t r = 0; r < m.rows; ++r) {
    for (int64_t c = 0; c < m.cols; ++c) {
      const float v = m(r, c);
      if (std::isfinite(v)) image[c / block_cols][r / block_rows] = std::min<PLFLT>(image[c / block_cols][r / block_rows], v);
    }
  }
  for (auto& column : image) {
    for (PLFLT& v : column) v = std::isfinite(v) ? std::clamp<PLFLT>(v, low, high) : blank;
  }
  return image;
}

// A vertical colour bar right of the plot box, numbered and labelled on its right. (PLplot's
// plcolorbar draws an empty bar on every subpage but the first.)
void draw_colour_bar(plstream& pls, double low, double high, const std::string& label) {
  pls.vpor(0.83, 0.86, 0.12, 0.90);
  pls.wind(0, 1, low, high);
  constexpr int kSteps = 256;
  std::vector<PLFLT> column(kSteps);
  for (int i = 0; i < kSteps; ++i) column[i] = low + (high - low) * (i + 0.5) / kSteps;
  const PLFLT* image[] = {column.data(), column.data()};
  pls.image(image, 2, kSteps, 0, 1, low, high, low, high, 0, 1, low, high);
  pls.col0(kForeground);
  pls.box("bc", 0, 0, "bcmtv", 0, 0);
  pls.mtex("r", 4.6, 0.5, 0.5, label.c_str());
}

void draw_panel(plstream& pls, const Matrix<float>& m, const MatrixImageOptions& o, std::pair<double, double> range) {
  const auto [low, high] = range;
  const double x0 = -0.5, x1 = m.cols - 0.5, top = -0.5, bottom = m.rows - 0.5;
  pls.vpor(0.13, 0.80, 0.12, 0.90);  // the colour bar goes right of the box
  if (o.row_zero_at_top) {
    pls.wind(x0, x1, bottom, top);
  } else {
    pls.wind(x0, x1, top, bottom);
  }
  set_colour_map(pls, o.colour_map);
  const double blank = high + (high - low) + 1;
  const std::vector<std::vector<PLFLT>> image = image_of(m, low, high, blank);
  std::vector<const PLFLT*> columns;
  for (const auto& column : image) columns.push_back(column.data());
  pls.image(columns.data(), static_cast<PLINT>(image.size()), static_cast<PLINT>(image[0].size()), x0, x1, top, bottom,
            low, high, x0, x1, top, bottom);

  std::vector<LegendEntry> entries;
  std::vector<std::pair<double, double>> box_points;
  for (size_t i = 0; i < o.markers.size(); ++i) {
    const MarkerSet& set = o.markers[i];
    const int colour = set.colour.value_or(default_marker_colour(i));
    std::vector<PLFLT> x, y;
    for (const auto& [col, row] : set.points) {
      x.push_back(col);
      y.push_back(row);
      const double v = (row - top) / (bottom - top);
      box_points.push_back({(col - x0) / (x1 - x0), o.row_zero_at_top ? 1 - v : v});
    }
    pls.col0(colour);
    pls.schr(0, glyph_scale(set.style) * set.size);
    pls.string(static_cast<PLINT>(x.size()), x.data(), y.data(), glyph(set.style));
    pls.schr(0, 1.0);
    if (!set.name.empty()) entries.push_back({set.name, colour, false, glyph(set.style), glyph_scale(set.style) * set.size});
  }

  pls.col0(kForeground);
  pls.width(1.0);
  pls.box("bcnst", 0, 0, "bcnstv", 0, 0);
  pls.mtex("b", 3.0, 0.5, 0.5, o.x_label.c_str());
  pls.mtex("l", y_label_distance(top, bottom), 0.5, 0.5, o.y_label.c_str());
  pls.schr(0, 1.25);
  pls.mtex("t", 1.2, 0.5, 0.5, o.title.c_str());
  pls.schr(0, 1.0);

  if (!entries.empty()) draw_legend(pls, entries, place_legend(pls, entries, box_points, false));
  draw_colour_bar(pls, low, high, o.value_label);
}

}  // namespace

void write_matrix_image(const std::string& path, const Matrix<float>& matrix, const MatrixImageOptions& options,
                        Size size) {
  write_matrix_panels(path, {{&matrix, options}}, size);
}

void write_matrix_panels(const std::string& path, const std::vector<MatrixPanel>& panels, Size size) {
  format_of(path);  // an unknown extension is reported before the data
  if (panels.empty()) throw UserError(path + ": nothing to plot, no panels given");
  std::vector<std::pair<double, double>> ranges;
  for (const MatrixPanel& panel : panels) {
    if (panel.matrix == nullptr) throw UserError(path + ": a panel has no matrix");
    ranges.push_back(value_range(path, *panel.matrix, panel.options));
    check_markers(path, *panel.matrix, panel.options);
  }
  write_figure(path, size, static_cast<int>(panels.size()), [&](plstream& pls) {
    for (size_t i = 0; i < panels.size(); ++i) {
      pls.adv(static_cast<PLINT>(i + 1));
      draw_panel(pls, *panels[i].matrix, panels[i].options, ranges[i]);
    }
  });
}

}  // namespace plot
}  // namespace seqmatchnet
