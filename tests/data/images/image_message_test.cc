// Camera images as ROS messages carry them (data/images/image_message.h): every encoding decoded
// to the cv::Mat decode_image gives for the same picture as a file, on the shared Nordland frames
// and on single pixels of each layout, and every malformed message a one-line reason.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/data/images/image_message.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/data/io/npy.h"
#include "tests/support/nordland_traversal.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

const fs::path kNordland = test::nordland_folder();

class ImageMessage : public test::TempFolderTest {
 protected:
  ImageMessage() : TempFolderTest("image_message_") {}

  // decode_image of `pixels` written as a PNG file.
  cv::Mat as_png_file(const cv::Mat& pixels, const std::string& name) {
    const std::string file = path(name + ".png");
    EXPECT_TRUE(cv::imwrite(file, pixels));
    return decode_image(file);
  }
  std::string write_bytes(const std::string& name, const std::vector<uint8_t>& bytes) {
    const std::string file = path(name);
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    return file;
  }
};

RawImageMessage raw(const std::string& encoding, uint32_t width, uint32_t height, uint32_t step,
                    const std::vector<uint8_t>& data, bool big_endian = false) {
  return {encoding, width, height, step, big_endian, data.data(), data.size()};
}

void expect_same_mat(const cv::Mat& a, const cv::Mat& b) {
  ASSERT_EQ(a.type(), b.type());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
}

TEST_F(ImageMessage, NordlandFramesAsMono8MessagesEqualTheirPngFilesWithAndWithoutPaddedRows) {
  const ImageStack stack = read_npy_image_stack((kNordland / "winter_pixels.npy").string());
  ASSERT_EQ(stack.height, 32);
  ASSERT_EQ(stack.width, 64);
  const size_t frame_bytes = static_cast<size_t>(stack.height * stack.width);
  for (int64_t n : {0, 20, 777, 1799}) {
    const uint8_t* frame = stack.pixels.data() + n * frame_bytes;
    const cv::Mat pixels(32, 64, CV_8UC1, const_cast<uint8_t*>(frame));
    const cv::Mat file = as_png_file(pixels, "f" + std::to_string(n));
    const std::vector<uint8_t> tight(frame, frame + frame_bytes);
    expect_same_mat(decode_raw_image(raw("mono8", 64, 32, 64, tight), "m"), file);
    // A camera driver may pad its rows (step > width): the padding is not part of the image.
    std::vector<uint8_t> padded(80 * 32, 0xAB);
    for (int y = 0; y < 32; ++y) std::copy(frame + y * 64, frame + (y + 1) * 64, padded.begin() + y * 80);
    expect_same_mat(decode_raw_image(raw("mono8", 64, 32, 80, padded), "m"), file);
    // The same frame compressed: the bytes decode as the file of those bytes does.
    for (const char* ext : {".png", ".jpg"}) {
      std::vector<uint8_t> bytes;
      ASSERT_TRUE(cv::imencode(ext, pixels, bytes));
      expect_same_mat(decode_compressed_image(ext == std::string(".png") ? "png" : "mono8; jpeg compressed mono8", bytes, "m"),
                      decode_image(write_bytes("c" + std::to_string(n) + ext, bytes)));
    }
  }
}

TEST_F(ImageMessage, ColourAlphaAndSixteenBitEncodingsDecodeAsTheirPngsDo) {
  // One pixel (10, 20, 30) in each colour layout; decode_image gives BGR without alpha.
  const std::vector<uint8_t> rgb = {10, 20, 30}, rgba = {10, 20, 30, 99};
  const std::vector<uint8_t> bgr = {30, 20, 10}, bgra = {30, 20, 10, 99};
  const cv::Mat expected(1, 1, CV_8UC3, cv::Scalar(30, 20, 10));
  for (const auto& [encoding, data] : std::vector<std::pair<std::string, std::vector<uint8_t>>>{
           {"rgb8", rgb}, {"bgr8", bgr}, {"8UC3", bgr}, {"rgba8", rgba}, {"bgra8", bgra}, {"8UC4", bgra}}) {
    SCOPED_TRACE(encoding);
    const RawImageMessage m = raw(encoding, 1, 1, static_cast<uint32_t>(data.size()), data);
    expect_same_mat(decode_raw_image(m, "m"), expected);
    // raw_image_pixels keeps the alpha the bag reader writes; its PNG reads back as decode_raw_image.
    EXPECT_EQ(raw_image_pixels(m, "m").channels(), static_cast<int>(data.size()));
    expect_same_mat(as_png_file(raw_image_pixels(m, "m"), encoding), decode_raw_image(m, "m"));
  }
  // 16-bit samples in either byte order come out as numbers: 0x1234 and 0x0102.
  const cv::Mat little = decode_raw_image(raw("mono16", 1, 1, 2, {0x34, 0x12}), "m");
  ASSERT_EQ(little.type(), CV_16UC1);
  EXPECT_EQ(little.at<uint16_t>(0, 0), 0x1234);
  const cv::Mat big = decode_raw_image(raw("16UC1", 1, 1, 2, {0x01, 0x02}, true), "m");
  EXPECT_EQ(big.at<uint16_t>(0, 0), 0x0102);
  expect_same_mat(as_png_file(big, "big"), big);
  // A 2 x 2 mono16 image with rows padded to 6 bytes.
  const cv::Mat padded = decode_raw_image(raw("mono16", 2, 2, 6, {1, 0, 2, 0, 0xEE, 0xEE, 3, 0, 4, 0, 0xEE, 0xEE}), "m");
  EXPECT_EQ(padded.at<uint16_t>(0, 1), 2);
  EXPECT_EQ(padded.at<uint16_t>(1, 0), 3);
  expect_same_mat(as_png_file(padded, "padded"), padded);
}

TEST_F(ImageMessage, EveryMalformedRawImageIsOneLineNamingWhatIsWrong) {
  const std::vector<uint8_t> eight(8, 1);
  const std::string m = "/cam message 4";
  EXPECT_EQ(test::error_of([&] { decode_raw_image(raw("bayer_rggb8", 2, 4, 2, eight), m); }),
            m + ": encoding 'bayer_rggb8' is not supported (expected one of mono8, mono16, rgb8, bgr8, rgba8, bgra8, "
                "8UC1, 8UC3, 8UC4, 16UC1)");
  EXPECT_EQ(test::error_of([&] { decode_raw_image(raw("mono8", 0, 4, 2, eight), m); }),
            m + ": image is 0 x 4 pixels, expected at least 1 x 1");
  EXPECT_EQ(test::error_of([&] { decode_raw_image(raw("mono16", 4, 1, 7, eight), m); }),
            m + ": step 7 is below width 4 x 2 bytes a pixel (mono16)");
  EXPECT_EQ(test::error_of([&] { decode_raw_image(raw("mono16", 4, 1, 9, eight), m); }),
            m + ": step 9 is not a multiple of the 2 bytes of a mono16 sample");
  EXPECT_EQ(test::error_of([&] { decode_raw_image(raw("mono8", 2, 5, 2, eight), m); }),
            m + ": 8 bytes of data, expected step 2 x height 5 = 10");
  EXPECT_EQ(test::error_of([&] { decode_raw_image(raw("rgb8", 2, 2, 6, std::vector<uint8_t>(30)), m); }),
            m + ": 30 bytes of data, expected step 6 x height 2 = 12");
  EXPECT_EQ(raw_image_problem(raw("mono8", 2, 4, 2, eight)), "");
}

TEST_F(ImageMessage, EveryMalformedCompressedImageIsOneLineNamingWhatIsWrong) {
  const cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(90));
  std::vector<uint8_t> png, jpeg;
  ASSERT_TRUE(cv::imencode(".png", grey, png));
  ASSERT_TRUE(cv::imencode(".jpg", grey, jpeg));
  const std::string m = "/cam message 2";
  EXPECT_EQ(test::error_of([&] { decode_compressed_image("tiff", png, m); }),
            m + ": format 'tiff' names neither jpeg nor png (expected a compressed image of either)");
  EXPECT_EQ(test::error_of([&] { decode_compressed_image("jpeg", png, m); }),
            m + ": format 'jpeg' says JPEG, but the data does not start like one");
  EXPECT_EQ(test::error_of([&] { decode_compressed_image("png", jpeg, m); }),
            m + ": format 'png' says PNG, but the data does not start like one");
  EXPECT_EQ(test::error_of([&] { decode_compressed_image("png", {}, m); }),
            m + ": format 'png' says PNG, but the data does not start like one");
  EXPECT_EQ(test::error_of([&] { decode_compressed_image("16UC1; compressedDepth png", png, m); }),
            m + ": format '16UC1; compressedDepth png' is a compressedDepth image (a depth map behind a 12-byte "
                "header), expected a camera image in jpeg or png");
  for (const auto& [format, bytes] : {std::pair{"png", png}, std::pair{"jpeg", jpeg}}) {
    const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
    EXPECT_EQ(test::error_of([&] { decode_compressed_image(format, cut, m); }),
              m + ": cannot decode: truncated (the file ends early)");
  }
  std::string problem;
  EXPECT_EQ(compressed_image_extension("JPEG", jpeg.data(), jpeg.size(), &problem), ".jpg");
  EXPECT_EQ(compressed_image_extension("bgr8; png compressed bgr8", png.data(), png.size(), &problem), ".png");
  EXPECT_EQ(problem, "");
}

}  // namespace
}  // namespace seqmatchnet
