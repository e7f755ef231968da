#include "seqmatchnet/localize/frame_feed.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/data/images/natural_order.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

double modification_seconds(const std::string& file) {
  struct stat s {};
  if (::stat(file.c_str(), &s) != 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(s.st_mtim.tv_sec) + 1e-9 * static_cast<double>(s.st_mtim.tv_nsec);
}

}  // namespace

ArrivedFrame arrive(const FrameRef& ref) {
  ArrivedFrame f;
  f.name = ref.name;
  f.time = modification_seconds(ref.file);
  try {
    f.image = decode_image(ref.file);
  } catch (const UserError& e) {
    f.error = e.what();
  }
  return f;
}

FrameFeed::FrameFeed(const std::string& source, bool follow, double poll_seconds)
    : source_(source), follow_(follow), poll_seconds_(poll_seconds) {
  if (follow) {
    if (!fs::is_directory(source)) {
      throw UserError("--follow: watches a folder of images; " + source +
                      (fs::exists(source) ? " is not a folder" : ": folder not found"));
    }
    images_.kind = ImageSourceKind::kFolder;
    images_.path = source;
    return;
  }
  images_ = open_image_source(source, 1);
  if (images_.kind == ImageSourceKind::kVideo) video_ = std::make_unique<VideoFrames>(source, 1);
}

FrameFeed::~FrameFeed() = default;

int64_t FrameFeed::known_frames() const {
  return follow_ || video_ ? 0 : static_cast<int64_t>(images_.frames.size());
}

bool FrameFeed::next(ArrivedFrame& frame) {
  if (stop_requested()) return false;
  if (follow_) return next_followed(frame);
  if (video_) {
    DecodedFrame decoded;
    if (!video_->next(decoded)) return false;
    frame = ArrivedFrame{decoded.ref.name, decoded.ref.seconds, decoded.image, ""};
    return true;
  }
  if (next_ >= images_.frames.size()) return false;
  frame = arrive(images_.frames[next_++]);
  return true;
}

bool FrameFeed::next_followed(ArrivedFrame& frame) {
  while (ready_.empty()) {
    // One look: files whose size is the last look's are due; the others wait for the next.
    std::map<std::string, int64_t> sizes;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(source_, ec)) {
      const std::string name = entry.path().filename().string();
      if (taken_.count(name) || !is_image_file_name(name) || !entry.is_regular_file(ec)) continue;
      const auto size = static_cast<int64_t>(entry.file_size(ec));
      if (ec) continue;  // gone between listing and asking
      sizes[name] = size;
      const auto seen = last_size_.find(name);
      if (seen != last_size_.end() && seen->second == size) ready_.push_back(name);
    }
    if (ec) throw UserError(source_ + ": cannot list the folder: " + ec.message());
    std::sort(ready_.begin(), ready_.end(), natural_less);
    last_size_ = std::move(sizes);
    if (!ready_.empty()) break;
    // Sleep in short steps so that a stop request ends the wait at once.
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(poll_seconds_);
    while (std::chrono::steady_clock::now() < until) {
      if (stop_requested()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  const std::string name = ready_.front();
  ready_.erase(ready_.begin());
  taken_.insert(name);
  last_size_.erase(name);
  frame = arrive(FrameRef{name, (fs::path(source_) / name).string()});
  return true;
}

}  // namespace seqmatchnet
