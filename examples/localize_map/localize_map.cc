// localize_map MAP FRAMES
//
// What a robot's own program does with seqmatchnet's library: open a map bundle that
// `seqmatchnet map` built (every file verified against its manifest, the model inside it loaded),
// then hand it frames one at a time, in arrival order, and act on each row as it comes back.
// FRAMES is either
//   a folder of images (or a .txt list of them, or a video), taken in file-name order as a
//   camera delivers them: a camera driver's decoded cv::Mat (grey or BGR, 8 or 16 bit) goes to
//   localize_image in the same way; or
//   a .npy of descriptor rows [M, D] computed elsewhere, D the map's input (manifest().input.dim).
// The options are `seqmatchnet localize`'s defaults (tracking, the map's calibrated threshold),
// so the two give the same rows for the same frames.
//
// Prints one CSV row per frame: frame; state (lost, localised, or skipped for a frame that could
// not be read); reference (the map frame matched, -1 when skipped); x, y (its place: UTM metres,
// or the positions the map was given; row.lat / row.lon too when the map knows its UTM zone);
// confidence (0 certain, 1 another place matches as well; 9 significant digits, the float32
// exactly); accepted (1: the confidence is within the map's calibrated threshold, so the place can
// be acted on). Bad input: one line on stderr, exit code 2.

#include <cstdio>
#include <exception>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/localize/frame_feed.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/runtime/device.h"

namespace {

// One frame's CSV row; its confidence as the float32 `seqmatchnet localize` writes (it is computed in double).
void print(const seqmatchnet::LocalizedFrame& row) {
  std::printf("%lld,%s,%lld,%.3f,%.3f,%.9g,%d\n", static_cast<long long>(row.frame),
              seqmatchnet::choice_name(row.state).c_str(), static_cast<long long>(row.reference), row.x, row.y,
              static_cast<double>(static_cast<float>(row.confidence)), row.accepted ? 1 : 0);
  std::fflush(stdout);  // each frame's row as soon as it is known, as a robot would use it
}

bool is_npy(const std::string& path) { return path.size() > 4 && path.compare(path.size() - 4, 4, ".npy") == 0; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MAP FRAMES (a folder of images, a .txt list, a video, or descriptors.npy)\n", argv[0]);
    return seqmatchnet::kUserErrorExitCode;
  }
  const std::string map = argv[1], frames = argv[2];
  // stdout carries the rows; the library's log (a frame resized to the map's size, a map without
  // calibration) goes to stderr.
  spdlog::set_default_logger(spdlog::stderr_color_mt("seqmatchnet"));
  // Every core, as `seqmatchnet localize` uses: LibTorch's own default here is one thread.
  seqmatchnet::configure_threads(0);
  try {
    seqmatchnet::Localizer localizer(map, seqmatchnet::LocalizerOptions{});
    if (is_npy(frames)) {
      const seqmatchnet::Matrix<float> rows = seqmatchnet::read_descriptor_matrix(frames);
      if (rows.cols != localizer.manifest().input.dim) {
        throw seqmatchnet::UserError(frames + ": " + std::to_string(rows.cols) + "-D descriptors, the map takes " +
                                     std::to_string(localizer.manifest().input.dim) + "-D");
      }
      std::printf("frame,state,reference,x,y,confidence,accepted\n");
      for (int64_t j = 0; j < rows.rows; ++j) print(localizer.localize_descriptor(rows.row(j), rows.cols, std::to_string(j)));
    } else {
      seqmatchnet::FrameFeed camera(frames, /*follow=*/false);  // true: keep watching the folder
      std::printf("frame,state,reference,x,y,confidence,accepted\n");
      seqmatchnet::ArrivedFrame frame;
      while (camera.next(frame)) {
        // A frame that cannot be decoded is a row of its own and restarts the trailing window.
        print(frame.image.empty() ? localizer.skip(frame.name, frame.time, frame.error)
                                  : localizer.localize_image(frame.image, frame.name, frame.time));
      }
    }
  } catch (const seqmatchnet::UserError& e) {
    std::fprintf(stderr, "localize_map: error: %s\n", e.what());
    return seqmatchnet::kUserErrorExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "localize_map: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
