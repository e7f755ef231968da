#pragma once
// What every figure shares: the output format (from the file extension), the page, the colours,
// and running PLplot so that it prints nothing, never ends the process, and never leaves a
// half-written file behind. The plot kinds (line_plot.h, matrix_image.h) draw on top of this.
//
// PLplot keeps global state: draw figures from one thread at a time. PLplot's warnings (plwarn)
// go straight to stderr with no way to catch them; the plot kinds check their input so that
// none arise (e.g. never an empty axis range).

#include <functional>
#include <string>

class plstream;

namespace seqmatchnet {
namespace plot {

enum class Format { kPng, kSvg };

// The format of `path` from its extension: ".png" -> PNG (PLplot device pngcairo), ".svg" -> SVG
// (svgcairo); case-insensitive. Anything else throws
// UserError("<path>: unknown plot format, expected .png or .svg").
Format format_of(const std::string& path);

// The size of the whole image in pixels (SVG: the width and height attributes, written in pt).
struct Size {
  int width = 900;
  int height = 600;
};

// Colour indices in PLplot's colour map 0, as set up by write_figure.
inline constexpr int kBackground = 0;   // white
inline constexpr int kForeground = 1;   // black: axes, text, legend frame
inline constexpr int kGridColour = 2;   // light grey
inline constexpr int kFirstSeries = 3;  // then kSeriesColours distinguishable colours (tab10)
inline constexpr int kSeriesColours = 8;
inline constexpr int kMagenta = kFirstSeries + kSeriesColours;  // for markers over a heat map
// The colour index of the i-th data series (cycles through the palette).
int series_colour(int i);

// The distance, in character heights, at which to write the label of a y axis spanning
// [low, high] (plmtex "l") so that it clears horizontal tick labels ("v" in plbox).
double y_label_distance(double low, double high);

// Writes the figure `path` with `draw`. PLplot is set up with the format's device, `size`,
// a white background, black text at a readable size, the palette above, and `columns`
// side-by-side subpages in one row; the first is current, pladv(i + 1) selects the i-th. The file is
// written under a temporary name and renamed when complete (common/atomic_file.h).
// Throws UserError naming `path` for an unknown extension, a missing folder, a size below
// 16x16 or an error reported by PLplot (its abort and exit handlers are replaced, so that such
// an error is neither printed nor ends the process); `path` is then untouched and no temporary
// is left.
void write_figure(const std::string& path, Size size, int columns, const std::function<void(plstream&)>& draw);

}  // namespace plot
}  // namespace seqmatchnet
