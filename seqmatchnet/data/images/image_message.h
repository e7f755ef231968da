#pragma once
// Camera images as ROS 1 messages carry them, decoded to exactly the cv::Mat that decode_image
// (image_source.h) gives for the same picture stored as a file, without ROS's own headers (the
// bag reader and the ROS node fill these views from their messages):
//
//   cv::Mat pixels = decode_raw_image(raw_image_message(msg), "/camera/image_raw message 12");
//   cv::Mat same = decode_compressed_image(c.format, c.data, "/camera/compressed message 3");
//
// So a frame that arrives on a topic is the same frame, pixel for pixel, as its PNG in a folder:
// a raw image is what decode_image reads back from its lossless PNG, a compressed one what it
// reads from the bytes written to a file.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace seqmatchnet {

// The fields of a sensor_msgs/Image. The data is not owned: it must outlive the view.
struct RawImageMessage {
  std::string encoding;         // mono8, mono16, rgb8, bgr8, rgba8, bgra8, 8UC1, 8UC3, 8UC4 or 16UC1
  uint32_t width = 0;           // pixels a row
  uint32_t height = 0;          // rows
  uint32_t step = 0;            // bytes a row: at least width x bytes a pixel (rows may be padded)
  bool big_endian = false;      // byte order of 16-bit samples
  const uint8_t* data = nullptr;  // step x height bytes, row after row
  size_t size = 0;              // bytes at data
};

// The view of a sensor_msgs/Image (or any struct with its fields); `image` must outlive it.
template <class ImageMessage>
RawImageMessage raw_image_message(const ImageMessage& image) {
  return {image.encoding, image.width, image.height, image.step, image.is_bigendian != 0,
          image.data.data(), image.data.size()};
}

// Why the image cannot be decoded, in one line, or "" when it can:
//   "encoding 'bayer_rggb8' is not supported (expected one of mono8, mono16, ...)"
//   "image is 0 x 4 pixels, expected at least 1 x 1"
//   "step 7 is below width 4 x 2 bytes a pixel (mono16)"
//   "step 9 is not a multiple of the 2 bytes of a mono16 sample"
//   "100 bytes of data, expected step 30 x height 4 = 120"
std::string raw_image_problem(const RawImageMessage& image);

// The pixels as a lossless PNG of the image stores them: CV_8U (8-bit encodings) or CV_16U
// (mono16, 16UC1, in this machine's byte order), with 1, 3 or 4 channels in OpenCV's order (BGR,
// BGRA: RGB swapped); a copy, rows unpadded. Throws UserError("<what>: <raw_image_problem>").
cv::Mat raw_image_pixels(const RawImageMessage& image, const std::string& what);

// What decode_image gives for that PNG: raw_image_pixels with alpha dropped (1 or 3 channels).
cv::Mat decode_raw_image(const RawImageMessage& image, const std::string& what);

// The file extension a sensor_msgs/CompressedImage's `format` names (".jpg" for one naming jpeg
// or jpg, ".png" for png, case-insensitive, as image_transport writes e.g. "mono8; jpeg
// compressed bgr8"), checked against the data's first bytes. On a problem returns "" and sets
// *problem to one line:
//   "format 'tiff' names neither jpeg nor png (expected a compressed image of either)"
//   "format 'jpeg' says JPEG, but the data does not start like one"
//   "format 'png; compressedDepth' is a compressedDepth image (...), expected a camera image in jpeg or png"
std::string compressed_image_extension(const std::string& format, const uint8_t* data, size_t size, std::string* problem);

// A compressed image's pixels, as decode_image gives them for its bytes written to a file.
// Throws UserError("<what>: <problem>") for the problems above and decode_image_bytes's
// (truncated data, bytes that do not decode).
cv::Mat decode_compressed_image(const std::string& format, const std::vector<uint8_t>& data, const std::string& what);

}  // namespace seqmatchnet
