#include "seqmatchnet/data/route/video_log.h"

#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/data/images/image_source.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

std::vector<RouteFrame> video_candidates(const std::string& video, const std::string& frames_dir, double start_seconds) {
  VideoFrames frames(video);
  std::vector<RouteFrame> out;
  DecodedFrame frame;
  while (frames.next(frame)) {
    RouteFrame r;
    r.name = frame.ref.name;
    r.video_frame = frame.ref.video_frame;
    r.file = (fs::path(frames_dir) / fmt::format("{:06d}.png", frame.ref.video_frame)).string();
    r.t = start_seconds + frame.ref.seconds;
    out.push_back(std::move(r));
  }
  if (out.empty()) throw UserError(video + ": no frames decoded (expected a video with at least one frame)");
  return out;
}

void write_video_frames(const std::string& video, const std::vector<RouteFrame>& frames) {
  std::map<int64_t, std::string> wanted;  // frame number -> file
  for (const RouteFrame& f : frames) {
    if (f.video_frame < 0 || f.file.empty()) throw UserError(f.name + ": not a frame of the video " + video);
    wanted[f.video_frame] = f.file;
  }
  if (wanted.empty()) return;
  for (const auto& [number, file] : wanted) {
    const fs::path folder = fs::path(file).parent_path();
    std::error_code ec;
    if (!folder.empty()) fs::create_directories(folder, ec);
    if (ec) throw UserError(folder.string() + ": cannot create the folder: " + ec.message());
  }
  Progress progress("write the frames of " + video, static_cast<int64_t>(wanted.size()), "frames");
  VideoFrames decoded(video);
  DecodedFrame frame;
  auto next = wanted.begin();
  while (next != wanted.end() && decoded.next(frame)) {
    if (frame.ref.video_frame != next->first) continue;
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", frame.image, png)) {
      throw UserError(fmt::format("{}: frame {}: cannot encode the image as PNG", video, next->first));
    }
    write_bytes_file(next->second, png.data(), png.size());
    progress.advance(1);
    ++next;
  }
  if (next != wanted.end()) {
    throw UserError(fmt::format("{}: has no frame {} (the video ended before it; was it changed since its frames "
                                "were listed?)",
                                video, next->first));
  }
  progress.finish();
}

}  // namespace seqmatchnet
