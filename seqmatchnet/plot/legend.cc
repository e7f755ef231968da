#include "seqmatchnet/plot/legend.h"

#include <plplot/plstream.h>

#include <algorithm>

#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {
namespace plot {
namespace {

constexpr double kSpacing = 1.7;      // distance between entries, in character heights
constexpr double kTextOffset = 0.8;   // gap between sample and text, in character widths
constexpr double kOffset = 0.02;      // gap between the legend and the plot box edges

struct Millimetres {
  double box_width, box_height, subpage_width, char_height;
};

Millimetres measure(plstream& pls) {
  PLFLT sx0, sx1, sy0, sy1, vx0, vx1, vy0, vy1, default_height, char_height;
  pls.gspa(sx0, sx1, sy0, sy1);
  pls.gvpd(vx0, vx1, vy0, vy1);
  pls.gchr(default_height, char_height);
  // gvpd is relative to the whole page, gspa in millimetres on the subpage. Subpages split the
  // page horizontally only (figure.h), so the page is as high as a subpage.
  PLFLT xp, yp;
  PLINT width_px, height_px, x_offset, y_offset;
  pls.gpage(xp, yp, width_px, height_px, x_offset, y_offset);
  const double page_height = sy1 - sy0, page_width = page_height * width_px / height_px;
  return {(vx1 - vx0) * page_width, (vy1 - vy0) * page_height, sx1 - sx0, char_height};
}

size_t code_points(const std::string& text) {
  return static_cast<size_t>(std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

// Length of the line or symbol sample, in character heights.
double sample_chars(const std::vector<LegendEntry>& entries) {
  return std::any_of(entries.begin(), entries.end(), [](const LegendEntry& e) { return e.line; }) ? 3.0 : 1.2;
}

// Estimated legend size in millimetres (generous: proportional fonts average ~0.6 em, digits and capitals more).
std::pair<double, double> legend_mm(const std::vector<LegendEntry>& entries, double char_height) {
  size_t longest = 0;
  for (const LegendEntry& e : entries) longest = std::max(longest, code_points(e.text));
  const double width = (sample_chars(entries) + kTextOffset + 2.0 + 0.72 * static_cast<double>(longest)) * char_height;
  const double height = (kSpacing * static_cast<double>(entries.size()) + 0.5) * char_height;
  return {width, height};
}

}  // namespace

LegendPlacement place_legend(plstream& pls, const std::vector<LegendEntry>& entries,
                             const std::vector<std::pair<double, double>>& data, bool allow_outside) {
  const Millimetres mm = measure(pls);
  const auto [width_mm, height_mm] = legend_mm(entries, mm.char_height);
  const double w = width_mm / mm.box_width + 0.01, h = height_mm / mm.box_height + 0.01;
  if (w > 1 - 2 * kOffset || h > 1 - 2 * kOffset) return {allow_outside, PL_POSITION_TOP | PL_POSITION_RIGHT};
  // Corners first, then the middles of the edges.
  const int places[8] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                         PL_POSITION_BOTTOM | PL_POSITION_RIGHT, PL_POSITION_BOTTOM | PL_POSITION_LEFT,
                         PL_POSITION_TOP, PL_POSITION_BOTTOM, PL_POSITION_RIGHT, PL_POSITION_LEFT};
  LegendPlacement best{false, places[0]};
  size_t best_covered = data.size() + 1;
  for (int place : places) {
    const double x0 = (place & PL_POSITION_RIGHT) ? 1 - kOffset - w : (place & PL_POSITION_LEFT) ? kOffset : 0.5 - w / 2;
    const double y0 = (place & PL_POSITION_TOP) ? 1 - kOffset - h : (place & PL_POSITION_BOTTOM) ? kOffset : 0.5 - h / 2;
    const size_t covered = static_cast<size_t>(std::count_if(data.begin(), data.end(), [&](const auto& p) {
      return p.first >= x0 - 0.01 && p.first <= x0 + w && p.second >= y0 - 0.01 && p.second <= y0 + h;
    }));
    if (covered < best_covered) {
      best_covered = covered;
      best.place = place;
    }
  }
  best.outside = allow_outside && best_covered > 0;
  return best;
}

double outside_legend_width(plstream& pls, const std::vector<LegendEntry>& entries) {
  const Millimetres mm = measure(pls);
  return (legend_mm(entries, mm.char_height).first + 2 * mm.char_height) / mm.subpage_width;
}

void draw_legend(plstream& pls, const std::vector<LegendEntry>& entries, LegendPlacement placement) {
  const int n = static_cast<int>(entries.size());
  if (n == 0) return;
  std::vector<PLINT> options, text_colours, colours, styles(n, 1), symbol_numbers(n, 1), zeros(n, 0);
  std::vector<PLFLT> line_widths(n, 2.6), symbol_scales, zero_scales(n, 0.0);
  std::vector<const char*> texts, symbols;
  for (const LegendEntry& e : entries) {
    options.push_back((e.line ? PL_LEGEND_LINE : 0) | (e.symbol.empty() ? 0 : PL_LEGEND_SYMBOL));
    if (options.back() == 0) options.back() = PL_LEGEND_NONE;
    text_colours.push_back(kForeground);
    colours.push_back(e.colour);
    texts.push_back(e.text.c_str());
    symbols.push_back(e.symbol.c_str());
    symbol_scales.push_back(e.symbol_scale);
  }
  const Millimetres mm = measure(pls);
  const PLINT position = placement.outside ? PL_POSITION_OUTSIDE | PL_POSITION_RIGHT
                                           : PL_POSITION_INSIDE | placement.place;
  PLFLT width = 0, height = 0;
  pls.legend(&width, &height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position,
             kOffset, placement.outside ? 0.0 : kOffset, sample_chars(entries) * mm.char_height / mm.box_width, kBackground, kForeground, 1, 0, 0, n, options.data(), kTextOffset,
             1.0, kSpacing, 0.0, text_colours.data(), texts.data(), zeros.data(), zeros.data(), zero_scales.data(),
             line_widths.data(), colours.data(), styles.data(), line_widths.data(), colours.data(),
             symbol_scales.data(), symbol_numbers.data(), symbols.data());
}

}  // namespace plot
}  // namespace seqmatchnet
