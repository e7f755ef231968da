#pragma once
// Where a traversal's frames come from: a folder of images, a list file of image paths, or a
// video. Images are read with OpenCV: JPEG, PNG, BMP, TIFF (and the other formats its imgcodecs
// reads), grey or colour, 8 or 16 bit; videos through OpenCV's FFmpeg backend.
//
//   const ImageSource source = open_image_source("drive1/", 1);  // folder: natural file-name order
//   for (const FrameRef& f : source.frames) ...                    // the frames, known up front
//   VideoFrames video("dashcam.mp4", 5);                           // a video: every 5th frame
//   DecodedFrame frame;
//   while (video.next(frame)) ...
//
// What a path is: a folder; a file ending in .txt (a list: one image path per line, relative to
// the list's folder unless absolute; blank lines and lines starting with # skipped); any other
// file is a video.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace seqmatchnet {

enum class ImageSourceKind { kFolder, kList, kVideo };

// One frame of a source.
struct FrameRef {
  std::string name;   // what identifies it to a user: the path as listed, or "video.mp4#120"
  std::string file;   // the image file to decode (empty for a video frame)
  int64_t video_frame = -1;                                 // the frame's number in the video (0-based)
  double seconds = std::numeric_limits<double>::quiet_NaN();  // its timestamp in the video
};

struct ImageSource {
  ImageSourceKind kind = ImageSourceKind::kFolder;
  std::string path;
  int64_t every_nth = 1;
  // Folder and list: every frame kept, in order. Video: empty (frames are known once decoded).
  std::vector<FrameRef> frames;
};

// File extensions taken from a folder (lower case): .jpg .jpeg .png .bmp .tif .tiff .webp .pgm
// .ppm .pbm .pnm .jp2 .exr .hdr (whatever else is in the folder is left alone).
bool is_image_file_name(const std::string& name);

// The source at `path`, keeping every `every_nth` frame (1 = all), the first one included.
// Throws UserError naming the path: missing; a folder without image files ("expected image
// files (.png, .jpg, ...)"); a list that is empty or names a missing file (with its line
// number); every_nth < 1. A video is only checked to exist here; VideoFrames opens it.
ImageSource open_image_source(const std::string& path, int64_t every_nth = 1);

// A decoded frame: the image as stored (CV_8U or CV_16U, 1 or 3 channels, BGR order), and
// which frame it is.
struct DecodedFrame {
  cv::Mat image;
  FrameRef ref;
};

// Decodes one image file. Throws UserError naming `file`: unreadable or not an image ("cannot
// decode: not an image OpenCV reads, or truncated"), or a depth other than 8 or 16 bit.
cv::Mat decode_image(const std::string& file);

// The same for an image file's bytes held in memory (e.g. a sensor_msgs/CompressedImage's data),
// each message naming `what` where decode_image names the file.
cv::Mat decode_image_bytes(const std::vector<unsigned char>& bytes, const std::string& what);

// The frames of a video in order, each with its number and timestamp.
class VideoFrames {
 public:
  // Throws UserError("<path>: cannot open the video (...)") when OpenCV cannot open it.
  VideoFrames(const std::string& path, int64_t every_nth = 1);
  ~VideoFrames();
  VideoFrames(const VideoFrames&) = delete;
  VideoFrames& operator=(const VideoFrames&) = delete;

  // The next kept frame; false at the end of the video.
  bool next(DecodedFrame& frame);
  // Frames the container announces (an estimate for some formats; 0 when unknown).
  int64_t announced_frames() const;

 private:
  struct Capture;
  std::unique_ptr<Capture> capture_;
  std::string path_;
  int64_t every_nth_;
  int64_t position_ = 0;  // the number of the next frame the capture gives
};

}  // namespace seqmatchnet

namespace seqmatchnet {

// Random access to the frames of a source, for figures: frame(i) decodes the i-th kept frame
// (a video is read forward to it, and reopened when an earlier frame is asked for).
class SourceFrames {
 public:
  explicit SourceFrames(const ImageSource& source);
  ~SourceFrames();
  // Frames the source holds (a video: counted once by reading it through).
  int64_t size();
  // UserError naming the source when `index` is outside it; as decode_image otherwise.
  cv::Mat frame(int64_t index);
  // Its name: the file name as listed, or "video.mp4#N".
  std::string name(int64_t index) const;

 private:
  ImageSource source_;
  std::unique_ptr<VideoFrames> video_;
  int64_t next_video_index_ = 0;
  int64_t video_size_ = -1;
};

}  // namespace seqmatchnet
