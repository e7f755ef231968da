#include "seqmatchnet/plot/line_plot.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/plot/legend.h"

namespace seqmatchnet {
namespace plot {
namespace {

constexpr const char* kMarker = "●";

void check(const std::string& path, const std::vector<Series>& series, const LinePlotOptions& options) {
  if (series.empty()) throw UserError(path + ": nothing to plot, no series given");
  for (const Series& s : series) {
    const std::string name = path + ": series '" + s.name + "'";
    if (s.x.empty()) throw UserError(name + " is empty");
    if (s.x.size() != s.y.size()) {
      throw UserError(name + " has " + std::to_string(s.x.size()) + " x values but " + std::to_string(s.y.size()) +
                      " y values");
    }
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) throw UserError(name + " has a value that is not finite");
      if (options.log_x && s.x[i] <= 0) throw UserError(name + " has x <= 0, which a log x axis cannot show");
    }
  }
  if (options.y_range && !(options.y_range->first < options.y_range->second)) {
    throw UserError(path + ": y range must have low < high");
  }
}

// [low, high] widened by `margin` of its span on each side (a point gets a unit-sized range).
std::pair<double, double> padded(double low, double high, double margin) {
  const double span = high > low ? high - low : std::max(1.0, std::abs(low));
  if (high <= low) margin = 0.5;
  return {low - margin * span, high + margin * span};
}

// A log x axis labelled 1, 2, 5, 10, 20, 50, ... (PLplot would write 10^0, 10^1, ...), with
// vertical grid lines at the labelled values.
void draw_log_x_axis(plstream& pls, double x0, double x1, double y0, double y1, bool grid) {
  for (int decade = static_cast<int>(std::floor(x0)); decade <= static_cast<int>(std::ceil(x1)); ++decade) {
    for (double step : {1.0, 2.0, 5.0}) {
      const double value = step * std::pow(10.0, decade);
      const double x = std::log10(value);
      if (x < x0 || x > x1) continue;
      if (grid) {
        pls.col0(kGridColour);
        pls.width(0.8);
        pls.join(x, y0, x, y1);
      }
      char label[32];
      std::snprintf(label, sizeof label, "%g", value);
      pls.col0(kForeground);
      pls.mtex("b", 1.4, (x - x0) / (x1 - x0), 0.5, label);
    }
  }
}

}  // namespace

void write_line_plot(const std::string& path, const std::vector<Series>& series, const LinePlotOptions& options) {
  format_of(path);  // an unknown extension is reported before the data
  check(path, series, options);
  const auto tx = [&](double x) { return options.log_x ? std::log10(x) : x; };
  double x_low = HUGE_VAL, x_high = -HUGE_VAL, y_low = HUGE_VAL, y_high = -HUGE_VAL;
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      x_low = std::min(x_low, tx(s.x[i]));
      x_high = std::max(x_high, tx(s.x[i]));
      y_low = std::min(y_low, s.y[i]);
      y_high = std::max(y_high, s.y[i]);
    }
  }
  const auto [x0, x1] = padded(x_low, x_high, options.margin);
  const auto [y0, y1] = options.y_range ? *options.y_range : padded(y_low, y_high, options.margin);

  std::vector<LegendEntry> entries;
  for (size_t i = 0; i < series.size(); ++i) {
    if (series[i].name.empty()) continue;
    const bool markers = series[i].markers_only;
    entries.push_back({series[i].name, series_colour(static_cast<int>(i)), !markers, markers ? kMarker : "", 0.8});
  }
  // The data in plot-box coordinates, lines sampled densely, for the legend to avoid.
  std::vector<std::pair<double, double>> box_points;
  const auto to_box = [&](double x, double y) { return std::make_pair((tx(x) - x0) / (x1 - x0), (y - y0) / (y1 - y0)); };
  for (const Series& s : series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      const auto a = to_box(s.x[i], s.y[i]);
      box_points.push_back(a);
      if (s.markers_only || i + 1 == s.x.size()) continue;
      const auto b = to_box(s.x[i + 1], s.y[i + 1]);
      for (int k = 1; k < 16; ++k) box_points.push_back({a.first + (b.first - a.first) * k / 16, a.second + (b.second - a.second) * k / 16});
    }
  }

  write_figure(path, options.size, 1, [&](plstream& pls) {
    pls.vpor(0.11, 0.96, 0.12, 0.91);
    pls.wind(x0, x1, y0, y1);
    LegendPlacement placement;
    if (options.legend && !entries.empty()) {
      placement = place_legend(pls, entries, box_points, true);
      if (placement.outside) {
        pls.vpor(0.11, 0.98 - outside_legend_width(pls, entries), 0.12, 0.91);
        pls.wind(x0, x1, y0, y1);
      }
    }
    if (options.log_x) {
      draw_log_x_axis(pls, x0, x1, y0, y1, options.grid);
    } else if (options.grid) {
      pls.col0(kGridColour);
      pls.width(0.8);
      pls.box("g", 0, 0, "g", 0, 0);
    }
    if (options.grid && options.log_x) {
      pls.col0(kGridColour);
      pls.width(0.8);
      pls.box("", 0, 0, "g", 0, 0);
    }
    pls.col0(kForeground);
    pls.width(1.2);
    pls.box(options.log_x ? "bcstl" : "bcnst", 0, 0, "bcnstv", 0, 0);
    pls.mtex("b", 3.0, 0.5, 0.5, options.x_label.c_str());
    pls.mtex("l", y_label_distance(y0, y1), 0.5, 0.5, options.y_label.c_str());
    pls.schr(0, 1.25);
    pls.mtex("t", 1.2, 0.5, 0.5, options.title.c_str());
    pls.schr(0, 1.0);
    for (size_t i = 0; i < series.size(); ++i) {
      const Series& s = series[i];
      std::vector<PLFLT> x(s.x.size());
      std::transform(s.x.begin(), s.x.end(), x.begin(), tx);
      pls.col0(series_colour(static_cast<int>(i)));
      if (s.markers_only) {
        pls.schr(0, 0.8);
        pls.string(static_cast<PLINT>(x.size()), x.data(), s.y.data(), kMarker);
        pls.schr(0, 1.0);
      } else {
        pls.width(2.6);
        pls.line(static_cast<PLINT>(x.size()), x.data(), s.y.data());
      }
    }
    pls.width(1.0);
    pls.col0(kForeground);
    if (options.legend && !entries.empty()) draw_legend(pls, entries, placement);
  });
}

}  // namespace plot
}  // namespace seqmatchnet
