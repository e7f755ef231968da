#pragma once
// Frames as they arrive, for `localize --images`: a folder, a .txt list or a video
// (data/images/image_source.h), each frame decoded when it is asked for. An unreadable frame is
// not an error of the run: it comes back with the reason, and `localize` writes a skipped row.
//
// --follow keeps watching a folder: image files that appear after the start (or were there
// already) are taken in natural file-name order, each once, a file only when its size has stayed
// the same over one look (a camera still writing it is left for the next), until a stop is
// requested (SIGINT or SIGTERM, common/stop_request.h). A camera that writes each frame under a
// temporary name and renames it into the folder is taken at the next look.

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>

#include <opencv2/core.hpp>

#include "seqmatchnet/data/images/image_source.h"

namespace seqmatchnet {

struct ArrivedFrame {
  std::string name;  // the file as listed or found, or "video.mp4#12"
  double time = std::numeric_limits<double>::quiet_NaN();  // a video's timestamp, a file's modification time (s)
  cv::Mat image;     // as decode_image gives it; empty when the frame could not be read
  std::string error;  // one line when it could not
};

class FrameFeed {
 public:
  // UserError for a source that cannot be opened (image_source.h's errors), or --follow of
  // anything but a folder ("--follow: watches a folder of images; drive.mp4 is a video").
  // poll_seconds: the pause between two looks at a followed folder.
  FrameFeed(const std::string& source, bool follow, double poll_seconds = 0.05);
  ~FrameFeed();

  // The next frame; false at the end of the source, or once a stop is requested.
  bool next(ArrivedFrame& frame);

  // Frames the source holds when known up front (a folder or list that is not followed), else 0.
  int64_t known_frames() const;

 private:
  bool next_followed(ArrivedFrame& frame);

  std::string source_;
  bool follow_ = false;
  double poll_seconds_ = 0.05;
  ImageSource images_;
  size_t next_ = 0;
  std::unique_ptr<VideoFrames> video_;
  std::set<std::string> taken_;                // followed files already given
  std::map<std::string, int64_t> last_size_;   // followed files seen at the last look, with their size
  std::vector<std::string> ready_;             // followed files due, in natural order
};

// The frame `ref` of a folder or list, decoded (or with its error).
ArrivedFrame arrive(const FrameRef& ref);

}  // namespace seqmatchnet
