// `seqmatchnet dataset bag` as a user runs it: two drives recorded as ROS 1 bags (raw camera
// frames and NavSatFix fixes, written here with rosbag_storage) become traversal folders whose
// frames/ hold the images kept; the folders train as they are; bad input is one line and writes
// nothing.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/data/route/utm.h"
#include "tests/support/cli_run.h"
#include "tests/support/ros_bag_writer.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_dataset_bag_test {

namespace fs = std::filesystem;

class CliDatasetBag : public test::TempFolderTest {
 protected:
  CliDatasetBag() : TempFolderTest("cli_dataset_bag_") {}

  test::RunResult run(const std::string& args) { return test::run_seqmatchnet_in(dir(), args); }

  // A drive of n textured 32 x 16 mono8 frames on /camera/image_raw, one a second, frame i 5 m
  // north of frame i - 1 from (63.43 N, 10.40 E), with a fix on /gps/fix at each frame's time;
  // after frame `gap_after` the drive stops for 100 s (none when -1).
  void write_drive_bag(const std::string& name, int n, int gap_after, double brightness) {
    test::TestBag bag(path(name));
    double t = 1000;
    for (int i = 0; i < n; ++i) {
      std::vector<uint8_t> pixels(32 * 16);
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x)
          pixels[static_cast<size_t>(y * 32 + x)] =
              static_cast<uint8_t>(std::min(255.0, brightness * ((x * 7 + y * 13 + i * 11) % 200)));
      bag.write("/camera/image_raw", test::raw_image(t, "mono8", 32, 16, 1, pixels));
      bag.write("/gps/fix", test::nav_sat_fix(t, 63.43 + i * 5.0 / 111194.9, 10.40));
      t += (i == gap_after) ? 100.0 : 1.0;
    }
    bag.close();
  }
};

TEST_F(CliDatasetBag, TwoBagsBecomeTraversalFoldersWithTheirFramesAndTrain) {
  write_drive_bag("summer.bag", 40, -1, 1.0);
  write_drive_bag("winter.bag", 40, 19, 0.8);
  const std::string topics = " --image-topic /camera/image_raw --gps-topic /gps/fix";
  const test::RunResult s = run("dataset bag --bag summer.bag" + topics + " --out route/summer");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("route/summer: 40 frames in 1 sequences (0 of 40 dropped), UTM zone 32N"), std::string::npos)
      << s.output;
  const test::RunResult w = run("dataset bag --bag winter.bag" + topics + " --out route/winter --gap-seconds 30");
  ASSERT_EQ(w.exit_code, 0) << w.output;
  EXPECT_NE(w.output.find("40 frames in 2 sequences"), std::string::npos) << w.output;

  const TraversalFolder summer = read_traversal_folder(path("route/summer"));
  const std::vector<std::string> images = read_traversal_images(summer);
  ASSERT_EQ(images.size(), 40u);
  EXPECT_EQ(images[3], "frames/000003.png");
  const cv::Mat third = cv::imread(path("route/summer/frames/000003.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(third.type(), CV_8UC1);
  EXPECT_EQ(third.at<uint8_t>(1, 2), (2 * 7 + 1 * 13 + 3 * 11) % 200);
  const Matrix<double> positions = read_traversal_positions(summer);
  EXPECT_NEAR(positions(3, 1), to_utm(63.43 + 3 * 5.0 / 111194.9, 10.40, 32).northing, 1e-3);
  const std::string yaml = test::read_file(path("route/summer/traversal.yaml"));
  EXPECT_NE(yaml.find(fs::absolute(path("summer.bag")).lexically_normal().string()), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("source: summer.bag (/gps/fix)"), std::string::npos) << yaml;
  const auto bounds = read_traversal_seq_bounds(read_traversal_folder(path("route/winter")));
  EXPECT_EQ(bounds[20], (std::pair<int64_t, int64_t>{20, 40}));

  // Rewritten every 12 m: frames/ holds the 14 frames kept and nothing of the first write.
  const test::RunResult sparse = run("dataset bag --bag summer.bag" + topics + " --out route/summer --every-metres 12");
  ASSERT_EQ(sparse.exit_code, 0) << sparse.output;
  EXPECT_NE(sparse.output.find("14 frames in 1 sequences (26 of 40 dropped)"), std::string::npos) << sparse.output;
  const auto files = std::distance(fs::directory_iterator(path("route/summer/frames")), fs::directory_iterator{});
  EXPECT_EQ(files, 14);
  ASSERT_EQ(run("dataset bag --bag summer.bag" + topics + " --out route/summer").exit_code, 0);

  // The folders train as they are.
  ASSERT_EQ(run("dataset stub --out route.yaml --reference route/summer --query route/winter --splits none").exit_code, 0);
  const test::RunResult trained =
      run("train route.yaml --set train.epochs=1 --set train.seq_len=3 --set eval.seq_len=3 "
          "--set 'data.describe.size=[32, 16]' --set data.describe.cache=cache --out run");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_TRUE(fs::exists(path("run/checkpoints/best.pt")));
}

TEST_F(CliDatasetBag, BadInputIsOneLineAndWritesNothing) {
  write_drive_bag("drive.bag", 5, -1, 1.0);
  test::expect_user_error(run("dataset bag --bag drive.bag --image-topic /camera --gps-topic /gps/fix --out route/x"),
                          {"drive.bag: no topic '/camera' (--image-topic: the bag has /camera/image_raw (sensor_msgs/Image)"});
  test::expect_user_error(run("dataset bag --bag drive.bag --image-topic /camera/image_raw --gps-topic /camera/image_raw "
                              "--out route/x"),
                          {"topic '/camera/image_raw' holds sensor_msgs/Image, expected sensor_msgs/NavSatFix (--gps-topic)"});
  test::expect_user_error(run("dataset bag --bag drive.bag --image-topic /camera/image_raw --out route/x"), {"--gps-topic is required", "dataset bag --help"});
  test::expect_user_error(run("dataset bag --bag none.bag --image-topic /a --gps-topic /b --out route/x"), {"none.bag: file not found"});
  test::expect_user_error(run("dataset bag --bag drive.bag --images frames --image-topic /a --gps-topic /b --out route/x"),
                          {"not expected", "--images"});
  test::expect_user_error(run("dataset images --images frames --image-topic /camera/image_raw --out route/x"),
                          {"not expected", "--image-topic"});
  test::expect_user_error(run("dataset bag --bag drive.bag --image-topic /camera/image_raw --gps-topic /gps/fix --out route/x "
                              "--start-time 2021-03-05T10:00:00Z"),
                          {"not expected", "--start-time"});
  EXPECT_FALSE(fs::exists(path("route/x")));

  // A frames/ folder of the user's own images (even numbered like a bag's) is refused, never removed.
  fs::create_directories(path("mine/frames"));
  write_file("mine/frames/000000.png", "the user's own image");
  test::expect_user_error(run("dataset bag --bag drive.bag --image-topic /camera/image_raw --gps-topic /gps/fix --out mine"),
                          {"mine/frames/: is not an earlier bag's or video's frames"});
  EXPECT_EQ(test::read_file(path("mine/frames/000000.png")), "the user's own image");
  EXPECT_FALSE(fs::exists(path("mine/traversal.yaml")));
}

TEST_F(CliDatasetBag, ADamagedRecordIsOurOneLineAndNothingFromRosItself) {
  write_drive_bag("drive.bag", 5, -1, 1.0);
  // The first field length of the bag's header record (after "#ROSBAG V2.0\n" and the record's
  // own length): far beyond the record, which ROS's header parser reports on its console.
  std::string bytes = test::read_file(path("drive.bag"));
  ASSERT_GT(bytes.size(), 21u);
  for (size_t i = 17; i < 21; ++i) bytes[i] = '\x7f';
  write_file("damaged.bag", bytes);
  const test::RunResult r =
      run("dataset bag --bag damaged.bag --image-topic /camera/image_raw --gps-topic /gps/fix --out route/x");
  test::expect_user_error(r, {"damaged.bag: cannot read as a ROS 1 bag: ", "invalid TCPROS header"});
  std::istringstream lines(r.output);
  int count = 0;
  for (std::string line; std::getline(lines, line);) count += line.empty() ? 0 : 1;
  EXPECT_EQ(count, 1) << "expected our one line and nothing else:\n" << r.output;
  EXPECT_FALSE(fs::exists(path("route/x")));
}

}  // namespace cli_dataset_bag_test
}  // namespace seqmatchnet
