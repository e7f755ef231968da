#pragma once
// Line plots of several named series: Recall@N curves (N on a log axis, recall in [0, 1]) and
// profiles such as the paper's Figure 2 (mean distance against position in the sequence).
//
//   plot::LinePlotOptions options;
//   options.title = "Nordland";
//   options.x_label = "N - number of top retrieved candidates";
//   options.y_label = "Recall@N";
//   options.log_x = true;
//   options.y_range = {{0.0, 1.0}};
//   plot::write_line_plot("recall.png", {{"SeqMatchNet", n, recall}, {"SeqSLAM", n, recall2}}, options);

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {
namespace plot {

struct Series {
  std::string name;  // legend text; series with an empty name are left out of the legend
  std::vector<double> x;
  std::vector<double> y;  // as many values as x
  bool markers_only = false;  // draw a marker at each point instead of a line through them
};

struct LinePlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  Size size;             // 900 x 600 pixels
  bool log_x = false;    // logarithmic x axis (all x must be > 0)
  // Fixed y range [low, high]; default: the range of the data widened by `margin` on each side.
  std::optional<std::pair<double, double>> y_range;
  double margin = 0.04;  // fraction of the data span added on each side of an automatic range
  bool grid = true;      // light grey grid lines at the major ticks
  bool legend = true;    // a legend of the named series, where it covers no data (else outside)
};

// Writes the series to `path` (.png or .svg, see figure.h), each in its own colour, in order.
// Throws UserError naming `path` when there are no series, a series is empty, its x and y differ
// in length, a value is not finite, log_x is set with an x <= 0, or y_range is empty; and for
// the reasons of write_figure.
void write_line_plot(const std::string& path, const std::vector<Series>& series, const LinePlotOptions& options = {});

}  // namespace plot
}  // namespace seqmatchnet
