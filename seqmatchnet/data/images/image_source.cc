#include "seqmatchnet/data/images/image_source.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/natural_order.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<FrameRef> keep_every_nth(std::vector<FrameRef> all, int64_t every_nth) {
  if (every_nth == 1) return all;
  std::vector<FrameRef> kept;
  for (size_t i = 0; i < all.size(); i += static_cast<size_t>(every_nth)) kept.push_back(std::move(all[i]));
  return kept;
}

std::vector<FrameRef> folder_frames(const std::string& path) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file(ec) && is_image_file_name(name)) names.push_back(name);
  }
  if (ec) throw UserError(path + ": cannot list the folder: " + ec.message());
  if (names.empty()) throw UserError(path + ": no image files in the folder (expected .png, .jpg, .bmp, .tif, ...)");
  std::sort(names.begin(), names.end(), natural_less);
  std::vector<FrameRef> frames;
  for (const std::string& n : names) frames.push_back({n, (fs::path(path) / n).string()});
  return frames;
}

std::vector<FrameRef> list_frames(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UserError(path + ": cannot read the image list");
  const fs::path base = fs::path(path).parent_path();
  std::vector<FrameRef> frames;
  std::string line;
  for (int64_t number = 1; std::getline(in, line); ++number) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    size_t start = 0;
    while (start < line.size() && (line[start] == ' ' || line[start] == '\t')) ++start;
    line = line.substr(start);
    if (line.empty() || line[0] == '#') continue;
    const fs::path file = fs::path(line).is_absolute() ? fs::path(line) : base / line;
    if (!fs::is_regular_file(file))
      throw UserError(path + ": line " + std::to_string(number) + ": " + file.string() + ": no such image file");
    frames.push_back({line, file.string()});
  }
  if (frames.empty()) throw UserError(path + ": the image list names no image (one path per line expected)");
  return frames;
}

// Whether a PNG reaches its IEND chunk, walking the chunks by their lengths (bytes after it, as
// some writers append, are fine).
bool png_reaches_iend(const std::vector<uchar>& b) {
  size_t at = 8;  // after the signature
  while (at + 8 <= b.size()) {
    const uint64_t length = (uint64_t{b[at]} << 24) | (uint64_t{b[at + 1]} << 16) | (uint64_t{b[at + 2]} << 8) | b[at + 3];
    if (b[at + 4] == 'I' && b[at + 5] == 'E' && b[at + 6] == 'N' && b[at + 7] == 'D') return true;
    at += 12 + length;  // length, type, data, CRC
  }
  return false;
}

// Whether a JPEG reaches the end-of-image marker of its primary image, walking the segments by
// their lengths (so an EXIF thumbnail's marker does not count) and the entropy-coded data of each
// scan (where 0xFF is followed by 0x00 or a restart marker). Data after the marker (the video of a
// motion photo, a maker's trailer) is fine.
bool jpeg_reaches_eoi(const std::vector<uchar>& b) {
  size_t at = 2;  // after SOI
  while (at + 2 <= b.size()) {  // the end-of-image marker is often the file's last two bytes
    if (b[at] != 0xff) return false;
    const uchar marker = b[at + 1];
    if (marker == 0xff) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xd9) return true;
    if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) {  // no length
      at += 2;
      continue;
    }
    if (at + 4 > b.size()) return false;
    at += 2 + ((size_t{b[at + 2]} << 8) | b[at + 3]);
    if (marker != 0xda) continue;
    // The scan's data runs to the next marker other than a stuffed 0xFF00 or a restart.
    while (at + 1 < b.size() && !(b[at] == 0xff && b[at + 1] != 0x00 && !(b[at + 1] >= 0xd0 && b[at + 1] <= 0xd7))) ++at;
  }
  return false;
}

// False for a PNG or JPEG cut short; true for anything else (other formats are left to OpenCV).
bool is_complete_png_or_jpeg(const std::vector<uchar>& b) {
  static const uchar kPng[] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (b.size() >= 8 && std::equal(std::begin(kPng), std::end(kPng), b.begin())) return png_reaches_iend(b);
  if (b.size() >= 2 && b[0] == 0xff && b[1] == 0xd8) return jpeg_reaches_eoi(b);
  return true;
}

}  // namespace

bool is_image_file_name(const std::string& name) {
  static const char* const kExtensions[] = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp",
                                            ".pgm", ".ppm",  ".pbm", ".pnm", ".jp2", ".exr",  ".hdr"};
  const std::string ext = lower(fs::path(name).extension().string());
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

ImageSource open_image_source(const std::string& path, int64_t every_nth) {
  if (every_nth < 1) throw UserError(path + ": every-nth must be >= 1, found " + std::to_string(every_nth));
  ImageSource source;
  source.path = path;
  source.every_nth = every_nth;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    source.kind = ImageSourceKind::kFolder;
    source.frames = keep_every_nth(folder_frames(path), every_nth);
  } else if (!fs::exists(path, ec)) {
    throw UserError(path + ": not found (expected a folder of images, a .txt list of image paths, or a video file)");
  } else if (lower(fs::path(path).extension().string()) == ".txt") {
    source.kind = ImageSourceKind::kList;
    source.frames = keep_every_nth(list_frames(path), every_nth);
  } else {
    source.kind = ImageSourceKind::kVideo;
  }
  return source;
}

cv::Mat decode_image(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError(file + ": no such image file");
  const std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decode_image_bytes(bytes, file);
}

cv::Mat decode_image_bytes(const std::vector<unsigned char>& bytes, const std::string& what) {
  // OpenCV logs its own warning for every image it cannot read; the UserError below says it once.
  static const bool quiet = (cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR), true);
  (void)quiet;
  // A PNG or JPEG cut short is named here: given to OpenCV, libpng and libjpeg would print
  // their own complaint on stderr beside ours.
  if (!is_complete_png_or_jpeg(bytes)) throw UserError(what + ": cannot decode: truncated (the file ends early)");
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    throw UserError(what + ": cannot decode: " + e.msg);
  }
  if (image.empty()) throw UserError(what + ": cannot decode: not an image OpenCV reads, or truncated");
  if (image.depth() != CV_8U && image.depth() != CV_16U)
    throw UserError(what + ": expected an 8- or 16-bit image, found another pixel depth (OpenCV depth " +
                    std::to_string(image.depth()) + ")");
  if (image.channels() == 4) {  // drop alpha: the scene is in the colour channels
    std::vector<cv::Mat> channels;
    cv::split(image, channels);
    channels.pop_back();
    cv::merge(channels, image);
  }
  if (image.channels() != 1 && image.channels() != 3)
    throw UserError(what + ": expected a grey or colour image, found " + std::to_string(image.channels()) + " channels");
  return image;
}

struct VideoFrames::Capture {
  cv::VideoCapture video;
};

VideoFrames::VideoFrames(const std::string& path, int64_t every_nth)
    : capture_(std::make_unique<Capture>()), path_(path), every_nth_(every_nth) {
  if (every_nth < 1) throw UserError(path + ": every-nth must be >= 1, found " + std::to_string(every_nth));
  bool opened = false;
  try {
    opened = capture_->video.open(path, cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    throw UserError(path + ": cannot open the video (" + e.msg + ")");
  }
  if (!opened)
    throw UserError(path + ": cannot open the video (not a format OpenCV's FFmpeg backend reads; for images give a "
                           "folder or a .txt list)");
}

VideoFrames::~VideoFrames() = default;

int64_t VideoFrames::announced_frames() const {
  const double n = capture_->video.get(cv::CAP_PROP_FRAME_COUNT);
  return n > 0 ? static_cast<int64_t>(n) : 0;
}

bool VideoFrames::next(DecodedFrame& frame) {
  for (;;) {
    cv::Mat image;
    if (!capture_->video.read(image) || image.empty()) return false;
    const double ms = capture_->video.get(cv::CAP_PROP_POS_MSEC);  // of the frame just read
    const int64_t number = position_++;
    if (number % every_nth_ != 0) continue;
    frame.image = image;
    frame.ref = FrameRef{path_ + "#" + std::to_string(number), "", number, ms / 1000.0};
    return true;
  }
}

}  // namespace seqmatchnet

namespace seqmatchnet {

SourceFrames::SourceFrames(const ImageSource& source) : source_(source) {}
SourceFrames::~SourceFrames() = default;

int64_t SourceFrames::size() {
  if (source_.kind != ImageSourceKind::kVideo) return static_cast<int64_t>(source_.frames.size());
  if (video_size_ < 0) {
    VideoFrames all(source_.path, source_.every_nth);
    DecodedFrame f;
    video_size_ = 0;
    while (all.next(f)) ++video_size_;
  }
  return video_size_;
}

std::string SourceFrames::name(int64_t index) const {
  if (source_.kind == ImageSourceKind::kVideo) return source_.path + "#" + std::to_string(index * source_.every_nth);
  if (index < 0 || index >= static_cast<int64_t>(source_.frames.size())) return "frame " + std::to_string(index);
  return source_.frames[static_cast<size_t>(index)].name;
}

cv::Mat SourceFrames::frame(int64_t index) {
  if (source_.kind != ImageSourceKind::kVideo) {
    if (index < 0 || index >= static_cast<int64_t>(source_.frames.size()))
      throw UserError(source_.path + ": frame " + std::to_string(index) + " asked for, the source has " +
                      std::to_string(source_.frames.size()));
    return decode_image(source_.frames[static_cast<size_t>(index)].file);
  }
  if (!video_ || index < next_video_index_) {
    video_ = std::make_unique<VideoFrames>(source_.path, source_.every_nth);
    next_video_index_ = 0;
  }
  DecodedFrame f;
  while (next_video_index_ <= index) {
    if (!video_->next(f))
      throw UserError(source_.path + ": frame " + std::to_string(index) + " asked for, the video has " +
                      std::to_string(next_video_index_));
    ++next_video_index_;
  }
  return f.image;
}

}  // namespace seqmatchnet
