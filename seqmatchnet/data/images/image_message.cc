#include "seqmatchnet/data/images/image_message.h"

#include <algorithm>
#include <cctype>
#include <cstring>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/image_source.h"

namespace seqmatchnet {

namespace {

// A raw encoding's OpenCV type and the conversion to OpenCV's channel order (-1: none).
struct RawEncoding {
  const char* name;
  int cv_type;
  int to_opencv_order;
};
const RawEncoding kRawEncodings[] = {
    {"mono8", CV_8UC1, -1},
    {"mono16", CV_16UC1, -1},
    {"rgb8", CV_8UC3, cv::COLOR_RGB2BGR},
    {"bgr8", CV_8UC3, -1},
    {"rgba8", CV_8UC4, cv::COLOR_RGBA2BGRA},
    {"bgra8", CV_8UC4, -1},
    {"8UC1", CV_8UC1, -1},
    {"8UC3", CV_8UC3, -1},  // OpenCV's own order, as cv_bridge writes a cv::Mat
    {"8UC4", CV_8UC4, -1},
    {"16UC1", CV_16UC1, -1},
};

const RawEncoding* raw_encoding(const std::string& name) {
  for (const RawEncoding& e : kRawEncodings) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

bool machine_is_big_endian() {
  const uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// The encodings a raw image may have, comma-separated, for messages.
std::string raw_image_encodings() {
  std::string out;
  for (const RawEncoding& e : kRawEncodings) out += std::string(out.empty() ? "" : ", ") + e.name;
  return out;
}

}  // namespace

std::string raw_image_problem(const RawImageMessage& image) {
  const RawEncoding* e = raw_encoding(image.encoding);
  if (e == nullptr) {
    return "encoding '" + image.encoding + "' is not supported (expected one of " + raw_image_encodings() + ")";
  }
  if (image.width == 0 || image.height == 0) {
    return fmt::format("image is {} x {} pixels, expected at least 1 x 1", image.width, image.height);
  }
  const size_t row_bytes = static_cast<size_t>(image.width) * CV_ELEM_SIZE(e->cv_type);
  if (image.step < row_bytes) {
    return fmt::format("step {} is below width {} x {} bytes a pixel ({})", image.step, image.width,
                       CV_ELEM_SIZE(e->cv_type), image.encoding);
  }
  if (image.step % CV_ELEM_SIZE1(e->cv_type) != 0) {
    return fmt::format("step {} is not a multiple of the {} bytes of a {} sample", image.step, CV_ELEM_SIZE1(e->cv_type),
                       image.encoding);
  }
  const size_t expected = static_cast<size_t>(image.step) * image.height;
  if (image.size != expected || (expected > 0 && image.data == nullptr)) {
    return fmt::format("{} bytes of data, expected step {} x height {} = {}", image.size, image.step, image.height,
                       expected);
  }
  return "";
}

cv::Mat raw_image_pixels(const RawImageMessage& image, const std::string& what) {
  const std::string problem = raw_image_problem(image);
  if (!problem.empty()) throw UserError(what + ": " + problem);
  const RawEncoding* e = raw_encoding(image.encoding);
  const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), e->cv_type,
                     const_cast<uint8_t*>(image.data), image.step);
  cv::Mat pixels;
  if (e->to_opencv_order >= 0) {
    cv::cvtColor(view, pixels, e->to_opencv_order);
  } else {
    pixels = view.clone();
  }
  if (CV_MAT_DEPTH(e->cv_type) == CV_16U && image.big_endian != machine_is_big_endian()) {
    for (int r = 0; r < pixels.rows; ++r) {
      auto* row = pixels.ptr<uint16_t>(r);
      for (int c = 0; c < pixels.cols * pixels.channels(); ++c) row[c] = static_cast<uint16_t>((row[c] >> 8) | (row[c] << 8));
    }
  }
  return pixels;
}

cv::Mat decode_raw_image(const RawImageMessage& image, const std::string& what) {
  cv::Mat pixels = raw_image_pixels(image, what);
  if (pixels.channels() == 4) cv::cvtColor(pixels, pixels, cv::COLOR_BGRA2BGR);  // as decode_image drops alpha
  return pixels;
}

std::string compressed_image_extension(const std::string& format, const uint8_t* data, size_t size, std::string* problem) {
  std::string f = format;
  std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return std::tolower(c); });
  if (f.find("jpeg") != std::string::npos || f.find("jpg") != std::string::npos) {
    if (size < 3 || data[0] != 0xFF || data[1] != 0xD8 || data[2] != 0xFF) {
      *problem = "format '" + format + "' says JPEG, but the data does not start like one";
      return "";
    }
    return ".jpg";
  }
  if (f.find("png") != std::string::npos) {
    static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (f.find("compresseddepth") != std::string::npos) {
      *problem = "format '" + format +
                 "' is a compressedDepth image (a depth map behind a 12-byte header), expected a camera image in jpeg or png";
      return "";
    }
    if (size < 8 || std::memcmp(data, kPng, 8) != 0) {
      *problem = "format '" + format + "' says PNG, but the data does not start like one";
      return "";
    }
    return ".png";
  }
  *problem = "format '" + format + "' names neither jpeg nor png (expected a compressed image of either)";
  return "";
}

cv::Mat decode_compressed_image(const std::string& format, const std::vector<uint8_t>& data, const std::string& what) {
  std::string problem;
  if (compressed_image_extension(format, data.data(), data.size(), &problem).empty()) {
    throw UserError(what + ": " + problem);
  }
  return decode_image_bytes(data, what);
}

}  // namespace seqmatchnet
