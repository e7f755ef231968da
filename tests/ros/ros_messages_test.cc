// What the node publishes for a localised frame (ros/localization_messages.h), field by field;
// camera frames as real sensor_msgs/Image messages decoded as their PNG files are; and the node's
// options refused in one line naming the key.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sensor_msgs/Image.h>

#include "seqmatchnet/data/images/image_message.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/ros/localization_messages.h"
#include "seqmatchnet/ros/ros_node_options.h"
#include "tests/support/nordland_traversal.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

// A frame localised at map frame 120, place (500010, 7000020) in UTM metres, with near-best
// matches spread along the route.
LocalizedFrame localised_row() {
  LocalizedFrame r;
  r.frame = 7;
  r.name = "/camera/image_raw@1700000000.250000000";
  r.time = 1700000000.25;
  r.state = LocalizerState::kLocalised;
  r.search = SearchMode::kTrack;
  r.window = 5;
  r.reference = 120;
  r.reference_name = "summer/000120.png";
  r.x = 500010;
  r.y = 7000020;
  r.lat = 63.1;
  r.lon = 10.2;
  r.distance = 0.75;
  r.confidence = 0.4;
  r.accepted = true;
  r.latency_ms = 3.5;
  r.spread_xx = 16;
  r.spread_xy = 4;
  r.spread_yy = 9;
  r.near_best = 3;
  r.top_references = {120, 121};
  r.top_distances = {0.75, 0.8};
  return r;
}

MessageHeader header() {
  MessageHeader h;
  h.stamp = ros::Time(1700000000, 250000000);
  h.frame_id = "map";
  return h;
}

TEST(RosMessages, PoseIsTheMatchedPlaceWithTheSpreadOfNearBestMatchesPlusTheRadiusAsCovariance) {
  const auto m = pose_message(localised_row(), header(), /*radius=*/10);
  EXPECT_EQ(m.header.stamp, ros::Time(1700000000, 250000000));
  EXPECT_EQ(m.header.frame_id, "map");
  EXPECT_EQ(m.pose.pose.position.x, 500010);
  EXPECT_EQ(m.pose.pose.position.y, 7000020);
  EXPECT_EQ(m.pose.pose.position.z, 0);
  EXPECT_EQ(m.pose.pose.orientation.w, 1);
  const auto& c = m.pose.covariance;
  // (radius / 2)^2 = 25 on the position's diagonal, over the spread 16 / 4 / 9.
  EXPECT_EQ(c[0], 41);
  EXPECT_EQ(c[1], 4);
  EXPECT_EQ(c[6], 4);
  EXPECT_EQ(c[7], 34);
  for (int i = 2; i < 6; ++i) EXPECT_EQ(c[i * 6 + i], kUnknownVariance) << i;
  double off_diagonal = 0;
  for (int i = 0; i < 36; ++i) {
    if (i != 0 && i != 1 && i != 6 && i != 7 && i % 7 != 0) off_diagonal += std::abs(c[i]);
  }
  EXPECT_EQ(off_diagonal, 0);
}

TEST(RosMessages, AnUnrivalledMatchOnAOneDimensionalMapStillHasTheRadiusAsItsUncertainty) {
  LocalizedFrame r = localised_row();
  r.y = LocalizedFrame::kNan;  // 1-D positions (a frame index)
  r.spread_xx = 0;
  r.spread_xy = r.spread_yy = LocalizedFrame::kNan;
  const PositionCovariance c = position_covariance(r, 2);
  EXPECT_EQ(c.xx, 1);
  EXPECT_EQ(c.xy, 0);
  EXPECT_EQ(c.yy, 1);
  EXPECT_EQ(pose_message(r, header(), 2).pose.pose.position.y, 0);
}

TEST(RosMessages, FixIsTheMatchedLatLonWhileLocalisedAndNoFixOtherwise) {
  const auto fixed = fix_message(localised_row(), header(), 10);
  EXPECT_EQ(fixed.status.status, sensor_msgs::NavSatStatus::STATUS_FIX);
  EXPECT_EQ(fixed.latitude, 63.1);
  EXPECT_EQ(fixed.longitude, 10.2);
  EXPECT_TRUE(std::isnan(fixed.altitude));
  EXPECT_EQ(fixed.position_covariance_type, sensor_msgs::NavSatFix::COVARIANCE_TYPE_APPROXIMATED);
  EXPECT_EQ(fixed.position_covariance[0], 41);  // east
  EXPECT_EQ(fixed.position_covariance[1], 4);
  EXPECT_EQ(fixed.position_covariance[4], 34);  // north
  EXPECT_EQ(fixed.position_covariance[8], kUnknownVariance);
  for (LocalizerState state : {LocalizerState::kLost, LocalizerState::kSkipped}) {
    LocalizedFrame r = localised_row();
    r.state = state;
    const auto lost = fix_message(r, header(), 10);
    EXPECT_EQ(lost.status.status, sensor_msgs::NavSatStatus::STATUS_NO_FIX);
    EXPECT_EQ(lost.status.status, -1);
    EXPECT_TRUE(std::isnan(lost.latitude) && std::isnan(lost.longitude));
    EXPECT_EQ(lost.position_covariance_type, sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN);
    EXPECT_EQ(lost.header.stamp, header().stamp);
  }
}

TEST(RosMessages, MatchCarriesEveryFieldOfTheRow) {
  const auto m = match_message(localised_row(), header(), 0.45);
  EXPECT_EQ(m.header.frame_id, "map");
  EXPECT_EQ(m.frame, 7);
  EXPECT_EQ(m.name, "/camera/image_raw@1700000000.250000000");
  EXPECT_EQ(m.state, seqmatchnet_msgs::Match::LOCALISED);
  EXPECT_EQ(m.search, "track");
  EXPECT_EQ(m.window, 5);
  EXPECT_EQ(m.reference, 120);
  EXPECT_EQ(m.reference_name, "summer/000120.png");
  EXPECT_EQ(m.x, 500010);
  EXPECT_EQ(m.y, 7000020);
  EXPECT_EQ(m.lat, 63.1);
  EXPECT_EQ(m.lon, 10.2);
  EXPECT_EQ(m.distance, 0.75);
  EXPECT_EQ(m.confidence, 0.4);
  EXPECT_TRUE(m.accepted);
  EXPECT_EQ(m.threshold, 0.45);
  EXPECT_EQ(m.latency_ms, 3.5);
  EXPECT_EQ(m.spread_xx, 16);
  EXPECT_EQ(m.spread_xy, 4);
  EXPECT_EQ(m.spread_yy, 9);
  EXPECT_EQ(m.near_best, 3);
  EXPECT_EQ(m.top_references, (std::vector<int64_t>{120, 121}));
  EXPECT_EQ(m.top_distances, (std::vector<double>{0.75, 0.8}));
  EXPECT_EQ(m.error, "");
  LocalizedFrame skipped;
  skipped.state = LocalizerState::kSkipped;
  skipped.error = "/cam@3.000000000: 8 bytes of data, expected step 2 x height 5 = 10";
  const auto s = match_message(skipped, header(), -1);
  EXPECT_EQ(s.state, seqmatchnet_msgs::Match::SKIPPED);
  EXPECT_EQ(s.reference, -1);
  EXPECT_EQ(s.error, skipped.error);
  EXPECT_EQ(match_message(LocalizedFrame{}, header(), -1).state, seqmatchnet_msgs::Match::LOST);
}

TEST(RosMessages, NordlandFramesAsSensorMsgsImagesDecodeAsTheirPngFiles) {
  const fs::path data = test::nordland_folder();
  const ImageStack stack = read_npy_image_stack((data / "winter_pixels.npy").string());
  const fs::path dir = fs::path(::testing::TempDir()) / ("ros_messages_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (int64_t n : {25, 900, 1799}) {
    const uint8_t* frame = stack.pixels.data() + n * stack.height * stack.width;
    sensor_msgs::Image m;
    m.encoding = "mono8";
    m.height = static_cast<uint32_t>(stack.height);
    m.width = static_cast<uint32_t>(stack.width);
    m.step = m.width;
    m.data.assign(frame, frame + m.step * m.height);
    const std::string png = (dir / (std::to_string(n) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(png, cv::Mat(m.height, m.width, CV_8UC1, m.data.data())));
    const cv::Mat from_message = decode_raw_image(raw_image_message(m), m.encoding);
    const cv::Mat from_file = decode_image(png);
    ASSERT_EQ(from_message.type(), from_file.type());
    EXPECT_EQ(cv::norm(from_message, from_file, cv::NORM_INF), 0) << n;
  }
  fs::remove_all(dir);
}

TEST(RosNodeOptions, EveryBadOptionIsOneLineNamingItsKey) {
  RosNodeOptions good;
  good.map = "maps/summer";
  good.image_topic = "/camera/image_raw";
  good.check("ros");
  const auto error_with = [&](auto change) {
    RosNodeOptions o = good;
    change(o);
    return test::error_of([&] { o.check("ros"); });
  };
  EXPECT_EQ(error_with([](RosNodeOptions& o) { o.map.clear(); }),
            "ros.map: expected a map bundle folder (seqmatchnet map --out MAP)");
  EXPECT_EQ(error_with([](RosNodeOptions& o) { o.image_topic = "/camera/image raw"; }),
            "ros.image_topic: expected a ROS topic name (letters, digits, _ and /), got '/camera/image raw'");
  EXPECT_EQ(error_with([](RosNodeOptions& o) { o.frame_id = ""; }),
            "ros.frame_id: expected a frame name without spaces (REP 105: map), got ''");
  EXPECT_EQ(error_with([](RosNodeOptions& o) { o.out = "rows.txt"; }),
            "ros.out: expected a .csv or .jsonl file for the rows, got 'rows.txt'");
  EXPECT_EQ(error_with([](RosNodeOptions& o) { o.queue_size = 0; }), "ros.queue_size: expected at least 1 image, got 0");
  EXPECT_EQ(error_with([](RosNodeOptions& o) { o.remappings = {"robot1"}; }),
            "ros.remappings: expected ROS remappings from:=to (e.g. __ns:=robot1), got 'robot1'");
  for (const char* name : {"/camera/image_raw", "camera", "~image", "/a1/b_2"}) EXPECT_TRUE(is_ros_name(name)) << name;
  for (const char* name : {"", "/", "~", "1camera", "/camera/", "/a//b", "/a-b", "/a b"}) {
    EXPECT_FALSE(is_ros_name(name)) << name;
  }
}

}  // namespace
}  // namespace seqmatchnet
