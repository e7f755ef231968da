// ROS 1 bags as camera logs (data/route/ros_bag.h): bags the test writes with rosbag_storage are
// read back by header stamp, their fixes projected like any track, their frames written out
// pixel for pixel (raw) or byte for byte (compressed); every bad bag is one line.

#include "seqmatchnet/data/route/ros_bag.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "seqmatchnet/data/route/utm.h"
#include "tests/support/ros_bag_writer.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

const RosBagTopics kTopics{"/cam/image", "/gps/fix"};

// A 3 x 2 mono8 image whose pixels are value + 0..5.
std::vector<uint8_t> mono_pixels(int value) {
  std::vector<uint8_t> d;
  for (int i = 0; i < 6; ++i) d.push_back(static_cast<uint8_t>(value + i));
  return d;
}

class RosBag : public test::TempFolderTest {
 protected:
  RosBag() : TempFolderTest("ros_bag_") {}

  // Five mono8 frames stamped t = 100.5 .. 104.5 but recorded out of order (2 before 1), and
  // fixes each second from t = 100 going north from (63.43 N, 10.40 E), with a NO_FIX among them.
  std::string write_raw_drive(const std::string& name,
                              rosbag::compression::CompressionType compression = rosbag::compression::Uncompressed) {
    const std::string file = path(name);
    test::TestBag bag(file, compression);
    const int order[5] = {0, 2, 1, 3, 4};
    for (int k = 0; k < 5; ++k) {
      const int i = order[k];
      bag.write(kTopics.image_topic, test::raw_image(100.5 + i, "mono8", 3, 2, 1, mono_pixels(10 * i)), 100.6 + k);
    }
    for (int s = 0; s <= 5; ++s) bag.write(kTopics.gps_topic, test::nav_sat_fix(100 + s, 63.43 + s * 1e-4, 10.40));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(103.2, 0, 0, -1));
    bag.close();
    return file;
  }

  // A bag of one image message and two fixes, for the bad-input cases.
  template <typename Image>
  std::string write_one_image(const std::string& name, const Image& image, double lat = 63.43) {
    const std::string file = path(name);
    test::TestBag bag(file);
    bag.write(kTopics.image_topic, image);
    bag.write(kTopics.gps_topic, test::nav_sat_fix(10, lat, 10.40));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(20, 63.431, 10.40));
    bag.close();
    return file;
  }
};

TEST_F(RosBag, RawImagesAndFixesAreReadByHeaderStampAndWrittenAsPngPixelForPixel) {
  const std::string file = write_raw_drive("drive.bag");
  const RosBagLog log = read_ros_bag_log(file, kTopics, 0);
  EXPECT_EQ(log.image_type, "sensor_msgs/Image");
  ASSERT_EQ(log.images.size(), 5u);
  // In stamp order; message indices are the bag's record order (frame 2 was the second message).
  const int64_t messages[5] = {0, 2, 1, 3, 4};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(log.images[i].stamp, 100.5 + static_cast<double>(i));
    EXPECT_EQ(log.images[i].message, messages[i]);
    EXPECT_EQ(log.images[i].extension, ".png");
  }
  EXPECT_EQ(log.fixes_without_position, 1);
  ASSERT_EQ(log.track.fixes.size(), 6u);
  EXPECT_TRUE(log.track.has_times && log.track.projected);
  EXPECT_EQ(log.track.zone, 32);
  const UtmPosition third = to_utm(63.43 + 3e-4, 10.40, 32);
  EXPECT_DOUBLE_EQ(log.track.fixes[3].easting, third.easting);
  EXPECT_DOUBLE_EQ(log.track.fixes[3].northing, third.northing);
  EXPECT_DOUBLE_EQ(log.track.fixes[3].t, 103);

  const std::string frames = path("out/frames");
  const std::vector<RouteFrame> candidates = ros_bag_candidates(log, frames);
  EXPECT_EQ(candidates[1].name, "drive.bag#2");
  EXPECT_EQ(candidates[1].file, frames + "/000002.png");
  const BuiltRoute route = build_route(candidates, log.track, {});
  ASSERT_EQ(route.frames.size(), 5u);
  // Halfway between the fixes at 101 and 102.
  const UtmPosition a = to_utm(63.43 + 1e-4, 10.40, 32), b = to_utm(63.43 + 2e-4, 10.40, 32);
  EXPECT_NEAR(route.frames[1].northing, (a.northing + b.northing) / 2, 1e-6);

  write_ros_bag_frames(log, frames, route.frames);
  for (size_t i = 0; i < 5; ++i) {
    const cv::Mat im = cv::imread(route.frames[i].file, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(im.type(), CV_8UC1) << route.frames[i].file;
    ASSERT_EQ(im.rows, 2);
    ASSERT_EQ(im.cols, 3);
    for (int p = 0; p < 6; ++p) EXPECT_EQ(im.at<uint8_t>(p / 3, p % 3), 10 * i + p) << i << " " << p;
  }
}

TEST_F(RosBag, Bz2AndLz4CompressedBagsReadLikeUncompressedOnes) {
  const RosBagLog plain = read_ros_bag_log(write_raw_drive("plain.bag"), kTopics, 0);
  for (const auto compression : {rosbag::compression::BZ2, rosbag::compression::LZ4}) {
    const std::string file = write_raw_drive("compressed.bag", compression);
    const RosBagLog log = read_ros_bag_log(file, kTopics, 0);
    ASSERT_EQ(log.images.size(), plain.images.size());
    ASSERT_EQ(log.track.fixes.size(), plain.track.fixes.size());
    EXPECT_EQ(log.images[1].message, 2);
    EXPECT_DOUBLE_EQ(log.track.fixes[4].northing, plain.track.fixes[4].northing);
    const std::vector<RouteFrame> frames = ros_bag_candidates(log, path("frames"));
    write_ros_bag_frames(log, path("frames"), frames);
    EXPECT_EQ(cv::imread(frames[3].file, cv::IMREAD_UNCHANGED).at<uint8_t>(1, 2), 35);
  }
}

TEST_F(RosBag, ColourAndSixteenBitImagesKeepTheirChannelsAndValues) {
  const std::string file = path("colour.bag");
  {
    test::TestBag bag(file);
    // rgb8: one pixel (10, 20, 30); bgra8: (1, 2, 3, 4); mono16 little-endian 0x1234 and big-endian 0x0102.
    bag.write(kTopics.image_topic, test::raw_image(10, "rgb8", 1, 1, 3, {10, 20, 30}));
    bag.write(kTopics.image_topic, test::raw_image(11, "bgra8", 1, 1, 4, {1, 2, 3, 4}));
    bag.write(kTopics.image_topic, test::raw_image(12, "mono16", 1, 1, 2, {0x34, 0x12}));
    sensor_msgs::Image big = test::raw_image(13, "16UC1", 1, 1, 2, {0x01, 0x02});
    big.is_bigendian = 1;
    bag.write(kTopics.image_topic, big);
    bag.write(kTopics.gps_topic, test::nav_sat_fix(9, 63.43, 10.40));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(14, 63.431, 10.40));
    bag.close();
  }
  const RosBagLog log = read_ros_bag_log(file, kTopics, 0);
  const std::vector<RouteFrame> frames = ros_bag_candidates(log, path("frames"));
  write_ros_bag_frames(log, path("frames"), frames);
  const cv::Mat rgb = cv::imread(frames[0].file, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));  // OpenCV reads BGR
  const cv::Mat bgra = cv::imread(frames[1].file, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgra.type(), CV_8UC4);
  EXPECT_EQ(bgra.at<cv::Vec4b>(0, 0), cv::Vec4b(1, 2, 3, 4));
  const cv::Mat little = cv::imread(frames[2].file, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(little.type(), CV_16UC1);
  EXPECT_EQ(little.at<uint16_t>(0, 0), 0x1234);
  EXPECT_EQ(cv::imread(frames[3].file, cv::IMREAD_UNCHANGED).at<uint16_t>(0, 0), 0x0102);
}

TEST_F(RosBag, CompressedImagesAreWrittenByteForByteWithTheirFormatsExtension) {
  cv::Mat im(8, 8, CV_8UC1, cv::Scalar(90));
  std::vector<uint8_t> jpeg, png;
  cv::imencode(".jpg", im, jpeg);
  cv::imencode(".png", im, png);
  const std::string file = path("compressed.bag");
  {
    test::TestBag bag(file);
    bag.write(kTopics.image_topic, test::compressed_image(10, "rgb8; jpeg compressed bgr8", jpeg));
    bag.write(kTopics.image_topic, test::compressed_image(11, "png", png));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(9, 63.43, 10.40));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(12, 63.431, 10.40));
    bag.close();
  }
  const RosBagLog log = read_ros_bag_log(file, kTopics, 0);
  EXPECT_EQ(log.image_type, "sensor_msgs/CompressedImage");
  const std::vector<RouteFrame> frames = ros_bag_candidates(log, path("frames"));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(fs::path(frames[0].file).extension(), ".jpg");
  EXPECT_EQ(fs::path(frames[1].file).extension(), ".png");
  write_ros_bag_frames(log, path("frames"), frames);
  const std::string jpeg_text(jpeg.begin(), jpeg.end()), png_text(png.begin(), png.end());
  EXPECT_EQ(test::read_file(frames[0].file), jpeg_text);
  EXPECT_EQ(test::read_file(frames[1].file), png_text);
}

TEST_F(RosBag, EveryBadBagIsOneLineNamingTheFileTopicAndMessage) {
  EXPECT_EQ(error_of([&] { read_ros_bag_log(path("none.bag"), kTopics, 0); }), path("none.bag") + ": file not found");
  write_file("text.bag", "not a bag at all\n");
  EXPECT_TRUE(contains(error_of([&] { read_ros_bag_log(path("text.bag"), kTopics, 0); }),
                       path("text.bag") + ": cannot read as a ROS 1 bag"));
  const std::string drive = write_raw_drive("drive.bag");
  std::string e = error_of([&] { read_ros_bag_log(drive, {"/camera", "/gps/fix"}, 0); });
  EXPECT_TRUE(contains(e, "no topic '/camera' (--image-topic: the bag has /cam/image (sensor_msgs/Image), /gps/fix "
                          "(sensor_msgs/NavSatFix))")) << e;
  e = error_of([&] { read_ros_bag_log(drive, {"/cam/image", "/cam/image"}, 0); });
  EXPECT_TRUE(contains(e, "topic '/cam/image' holds sensor_msgs/Image, expected sensor_msgs/NavSatFix (--gps-topic)")) << e;
  e = error_of([&] { read_ros_bag_log(drive, {"/gps/fix", "/gps/fix"}, 0); });
  EXPECT_TRUE(contains(e, "expected sensor_msgs/Image or sensor_msgs/CompressedImage (--image-topic)")) << e;

  const auto error_of_bag = [&](const std::string& file) {
    return error_of([&] { read_ros_bag_log(file, kTopics, 0); });
  };
  e = error_of_bag(write_one_image("stamp.bag", test::raw_image(0, "mono8", 3, 2, 1, mono_pixels(0))));
  EXPECT_TRUE(contains(e, "/cam/image message 0 has header stamp 0")) << e;
  e = error_of_bag(write_one_image("bayer.bag", test::raw_image(15, "bayer_rggb8", 3, 2, 1, mono_pixels(0))));
  EXPECT_TRUE(contains(e, "/cam/image message 0: encoding 'bayer_rggb8' is not supported (expected one of mono8")) << e;
  e = error_of_bag(write_one_image("short.bag", test::raw_image(15, "rgb8", 3, 2, 3, mono_pixels(0))));
  EXPECT_TRUE(contains(e, "/cam/image message 0: 6 bytes of data, expected step 9 x height 2 = 18")) << e;
  sensor_msgs::Image odd = test::raw_image(15, "mono16", 3, 2, 2, std::vector<uint8_t>(14, 0));
  odd.step = 7;  // 7 bytes a row: at least 3 x 2, but not a whole number of 16-bit samples
  e = error_of_bag(write_one_image("odd.bag", odd));
  EXPECT_TRUE(contains(e, "/cam/image message 0: step 7 is not a multiple of the 2 bytes of a mono16 sample")) << e;
  e = error_of_bag(write_one_image("tiff.bag", test::compressed_image(15, "tiff", {1, 2, 3})));
  EXPECT_TRUE(contains(e, "format 'tiff' names neither jpeg nor png")) << e;
  e = error_of_bag(write_one_image("fake.bag", test::compressed_image(15, "jpeg", {1, 2, 3})));
  EXPECT_TRUE(contains(e, "format 'jpeg' says JPEG, but the data does not start like one")) << e;
  e = error_of_bag(write_one_image("lat.bag", test::raw_image(15, "mono8", 3, 2, 1, mono_pixels(0)), 95));
  EXPECT_TRUE(contains(e, "/gps/fix message 0: latitude 95 is outside [-90, 90] degrees")) << e;

  const std::string no_fix = path("nofix.bag");
  {
    test::TestBag bag(no_fix);
    bag.write(kTopics.image_topic, test::raw_image(15, "mono8", 3, 2, 1, mono_pixels(0)));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(10, 0, 0, -1));
    bag.write(kTopics.gps_topic, test::nav_sat_fix(11, std::nan(""), 10, 0));
    bag.close();
  }
  e = error_of_bag(no_fix);
  EXPECT_TRUE(contains(e, "/gps/fix has no fix with a position (2 messages, all with status NO_FIX or NaN)")) << e;
}

}  // namespace
}  // namespace seqmatchnet
