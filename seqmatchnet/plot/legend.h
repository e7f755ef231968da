#pragma once
// The legend of a plot: placed in a corner or at an edge of the plot box where it covers no
// data, or outside the box on the right when every such place would cover some. Shared by the plot kinds.

#include <string>
#include <utility>
#include <vector>

class plstream;

namespace seqmatchnet {
namespace plot {

struct LegendEntry {
  std::string text;
  int colour = 1;           // colour map 0 index
  bool line = true;         // a line sample ...
  std::string symbol;       // ... and/or this glyph (UTF-8, e.g. "●"); empty = none
  double symbol_scale = 1.0;
};

// Where a legend goes.
struct LegendPlacement {
  bool outside = false;  // outside the plot box, on the right
  int place = 0;         // inside: PL_POSITION_TOP / _BOTTOM / _LEFT / _RIGHT or a corner (two of them)
};

// Chooses the placement for `entries` in the current viewport (set it first), given the data as
// points in normalised viewport coordinates ((0, 0) bottom-left, (1, 1) top-right of the plot
// box; sample lines densely). Tried in order: the corners top-right, top-left, bottom-right,
// bottom-left, then the middles of the top, bottom, right and left edges. With allow_outside
// the legend goes outside when each of them covers data, otherwise the place covering the
// fewest points wins.
LegendPlacement place_legend(plstream& pls, const std::vector<LegendEntry>& entries,
                             const std::vector<std::pair<double, double>>& data, bool allow_outside);

// The width of a legend outside the plot box, as a fraction of the subpage width.
double outside_legend_width(plstream& pls, const std::vector<LegendEntry>& entries);

// Draws the legend for the current viewport: white background, thin black frame.
void draw_legend(plstream& pls, const std::vector<LegendEntry>& entries, LegendPlacement placement);

}  // namespace plot
}  // namespace seqmatchnet
