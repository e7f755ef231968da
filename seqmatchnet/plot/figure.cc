#include "seqmatchnet/plot/figure.h"

#include <plplot/plstream.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <new>
#include <ostream>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"

namespace seqmatchnet {
namespace plot {
namespace {

// PLplot reports a fatal error through the exit handler and then calls exit(); throwing from
// the handler is the only way to keep the process alive. Non-fatal errors go to the abort
// handler and are then printed unless the stream has an error buffer (plsError); they are collected
// here and raised after drawing.
struct PlplotFatal {
  std::string message;
};
std::string pending_abort;

int throw_on_exit(const char* message) { throw PlplotFatal{message ? message : ""}; }
void collect_abort(const char* message) {
  if (pending_abort.empty()) pending_abort = message ? message : "unknown error";
}

// The FILE* that PLplot writes into, passing every byte on to the stream of
// write_stream_atomically: PLplot and cairo ignore what fwrite returns, so a full disk would give
// a truncated image; the stream remembers the failure and the write reports it with the reason.
// PLplot may fclose the FILE itself when it finishes; otherwise the destructor does.
class StreamFile {
 public:
  explicit StreamFile(std::ostream& out) : out_(out) {
    const cookie_io_functions_t io{nullptr, &StreamFile::write, nullptr, &StreamFile::close};
    file_ = fopencookie(this, "w", io);
    if (file_ == nullptr) throw std::bad_alloc();  // fopencookie fails only when out of memory
  }
  ~StreamFile() {
    if (!closed_) std::fclose(file_);
  }
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;
  std::FILE* get() const { return file_; }

 private:
  static ssize_t write(void* self, const char* data, size_t size) {
    static_cast<StreamFile*>(self)->out_.write(data, static_cast<std::streamsize>(size));
    return static_cast<ssize_t>(size);
  }
  static int close(void* self) {
    static_cast<StreamFile*>(self)->closed_ = true;
    return 0;
  }
  std::ostream& out_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
};

const char* device_of(Format format) { return format == Format::kPng ? "pngcairo" : "svgcairo"; }

bool device_available(const char* device) {
  // plgFileDevs fills caller-owned arrays of capacity `count` with PLplot's own strings.
  const char* menu[256];
  const char* names[256];
  const char** menu_p = menu;
  const char** names_p = names;
  int count = 256;
  plgFileDevs(&menu_p, &names_p, &count);
  return std::any_of(names, names + count, [&](const char* n) { return std::string(n) == device; });
}

void set_palette(plstream& pls) {
  static const int palette[kMagenta + 1][3] = {
      {255, 255, 255}, {0, 0, 0}, {215, 215, 215},  // background, foreground, grid
      {31, 119, 180},  {255, 127, 14}, {44, 160, 44}, {214, 39, 40},
      {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {23, 190, 207},
      {255, 0, 255}};
  const int n = kMagenta + 1;
  pls.scmap0n(n);
  for (int i = 0; i < n; ++i) pls.scol0(i, palette[i][0], palette[i][1], palette[i][2]);
}

}  // namespace

Format format_of(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  if (extension == ".png") return Format::kPng;
  if (extension == ".svg") return Format::kSvg;
  throw UserError(path + ": unknown plot format, expected .png or .svg");
}

int series_colour(int i) { return kFirstSeries + ((i % kSeriesColours) + kSeriesColours) % kSeriesColours; }

double y_label_distance(double low, double high) {
  if (high < low) std::swap(low, high);
  // PLplot puts ticks 1, 2 or 5 x 10^k apart, 3 to 10 of them; the labels are as wide as that
  // step's decimals need.
  const double step = std::pow(10.0, std::floor(std::log10(std::max(high - low, 1e-300) / 4)));
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  size_t chars = 1;
  for (double end : {std::ceil(low / step) * step, std::floor(high / step) * step}) {
    char label[64];
    std::snprintf(label, sizeof label, "%.*f", decimals, end + 0.0);
    chars = std::max(chars, std::string(label).size());
  }
  return 0.62 * static_cast<double>(chars) + 2.6;
}

void write_figure(const std::string& path, Size size, int columns, const std::function<void(plstream&)>& draw) {
  const char* device = device_of(format_of(path));
  if (size.width < 16 || size.height < 16) {
    throw UserError(path + ": plot size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                    " is too small, expected at least 16x16 pixels");
  }
  write_stream_atomically(path, [&](std::ostream& out) {
    StreamFile file(out);  // opened here rather than by PLplot, which would prompt on the terminal on failure
    struct Handlers {  // PLplot's defaults again afterwards, for any other use of PLplot
      Handlers() {
        plsexit(throw_on_exit);
        plsabort(collect_abort);
        pending_abort.clear();
      }
      ~Handlers() {
        plsexit(nullptr);
        plsabort(nullptr);
      }
    } handlers;
    if (!device_available(device)) {
      throw UserError(path + ": PLplot device " + device + " is not installed (Debian: plplot-driver-cairo)");
    }
    PLINT error_code = 0;
    char error_message[1024] = "";  // PLplot writes into it instead of printing (>= 160 bytes)
    try {
      auto pls = std::make_unique<plstream>();
      pls->sdev(device);  // also makes the new stream the current one, which plsError sets up
      plsError(&error_code, error_message);
      pls->sfile(file.get());
      pls->spage(0, 0, size.width, size.height, 0, 0);
      pls->scolbg(255, 255, 255);
      pls->ssub(std::max(1, columns), 1);
      pls->init();
      set_palette(*pls);
      // Text 2.5% of the subpage height (or width, if narrower): PLplot's default grows with
      // the page's width as well, which makes it too large on wide multi-panel figures.
      pls->adv(0);  // the first subpage; its size is known from now on
      PLFLT x0, x1, y0, y1;
      pls->gspa(x0, x1, y0, y1);
      pls->schr(0.025 * std::min(x1 - x0, y1 - y0), 1.0);
      pls->col0(kForeground);
      draw(*pls);
      pls.reset();  // plend1: finishes and closes the file
    } catch (const PlplotFatal& fatal) {
      throw UserError(path + ": plotting failed (PLplot: " + fatal.message + ")");
    }
    if (!pending_abort.empty()) throw UserError(path + ": plotting failed (PLplot: " + pending_abort + ")");
  });
}

}  // namespace plot
}  // namespace seqmatchnet
