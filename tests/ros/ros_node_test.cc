// The node (`seqmatchnet ros`) in a real ROS graph of its own, in a network namespace of its own
// with loopback alone (nothing in it reachable from outside): roscore on 127.0.0.1 at a free port,
// winter Nordland frames played from a bag by `rosbag play`, a map bundle of summer frames, and a
// listener standing for a robot's own node. Its --out rows equal `seqmatchnet localize --out` on
// the same frames as PNG files, and what it publishes equals the localiser's verdicts on those
// files (computed here as localize does), raw and compressed topics alike; bad images are
// skipped frames under one throttled warning; a master killed and started again on the same port
// is registered with again; SIGTERM stops it with exit 0. On the repository's Nordland frames.
// Skipped, saying why, without roscore and rosbag (Debian's ros-core) or a network namespace
// (not root).

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/route/utm.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "tests/ros/ros_processes.h"
#include "tests/support/cli_run.h"
#include "tests/support/nordland_descriptors.h"
#include "tests/support/ros_bag_writer.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

const fs::path kNordland = test::nordland_folder();
const char* kTopic = "/camera/image_raw";
const double kFirstStamp = 1700000000.0;  // the bag's first frame, then one every 0.1 s

// The map: summer frames [kMapFrom, kMapTo); the drive: winter frames from kDriveFrom on.
constexpr int64_t kMapFrom = 1300, kMapTo = 1600, kDriveFrom = 1400;

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

// A match as the listener heard it (match_listener.cc's line).
struct HeardMatch {
  std::string stamp, frame_id, name;
  int64_t frame = -1, reference = -1, window = -1;
  int state = -1;
  std::string error;
  double confidence = 0;
  bool accepted = false;
};

// The localiser's verdicts the node must have published, compared field by field.
void expect_same_match(const HeardMatch& heard, const LocalizedFrame& expected, size_t i) {
  EXPECT_EQ(heard.frame, expected.frame) << i;
  EXPECT_EQ(heard.reference, expected.reference) << i;
  EXPECT_EQ(heard.state, static_cast<int>(expected.state)) << i;  // LOST 0, LOCALISED 1, SKIPPED 2 in both
  EXPECT_EQ(heard.accepted, expected.accepted) << i;
  EXPECT_EQ(heard.window, expected.window) << i;
  if (std::isnan(expected.confidence)) {
    EXPECT_TRUE(std::isnan(heard.confidence)) << i;
  } else {
    EXPECT_EQ(heard.confidence, expected.confidence) << i;
  }
}

// A CSV file (row_writer.h's) as rows of column -> text.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> columns;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      if (quoted && line[i] == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (line[i] == '"') {
        quoted = !quoted;
      } else if (line[i] == ',' && !quoted) {
        cells.emplace_back();
      } else {
        cells.back() += line[i];
      }
    }
    if (columns.empty()) {
      columns = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < columns.size() && i < cells.size(); ++i) row[columns[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

std::vector<std::string> lines_starting(const std::string& file, const std::string& word) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(word + " ", 0) == 0) out.push_back(line);
  }
  return out;
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<HeardMatch> heard_matches(const std::string& file) {
  std::vector<HeardMatch> out;
  for (const std::string& line : lines_starting(file, "match")) {
    const auto w = words(line);  // match stamp frame_id frame state reference confidence accepted latency name
    HeardMatch m;
    m.stamp = w.at(1);
    m.frame_id = w.at(2);
    m.frame = std::stoll(w.at(3));
    m.state = std::stoi(w.at(4));
    m.reference = std::stoll(w.at(5));
    m.confidence = std::stod(w.at(6));
    m.accepted = w.at(7) == "1";
    m.window = std::stoll(w.at(9));
    m.name = w.at(10);
    const size_t error = line.find(m.name + " ") ;
    if (error != std::string::npos) m.error = line.substr(error + m.name.size() + 1);
    out.push_back(m);
  }
  return out;
}

class RosNode : public test::TempFolderTest {
 protected:
  RosNode() : TempFolderTest("ros_node_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    for (const char* program : {"roscore", "rosbag", "rostopic"}) {
      if (!on_path(program)) GTEST_SKIP() << program << " is not installed (Debian's ros-core): the node's graph tests are skipped";
    }
    // Before anything of the graph starts: roscpp's XML-RPC servers bind 0.0.0.0.
    const std::string refused = test::enter_private_network();
    if (!refused.empty()) {
      GTEST_SKIP() << "needs a private network namespace (unshare --net) so that roscpp's XML-RPC servers, which "
                      "bind 0.0.0.0, are unreachable from outside: "
                   << refused;
    }
    summer_ = read_npy_image_stack((kNordland / "summer_pixels.npy").string());
    winter_ = read_npy_image_stack((kNordland / "winter_pixels.npy").string());
  }

  cv::Mat frame(const ImageStack& s, int64_t n) const {
    return cv::Mat(static_cast<int>(s.height), static_cast<int>(s.width), CV_8UC1,
                   const_cast<uint8_t*>(s.pixels.data() + n * s.height * s.width));
  }

  test::RunResult run(const std::string& args) { return test::run_seqmatchnet_in(dir(), args); }

  // The summer map: frames [kMapFrom, kMapTo) as their raw patch-normalised descriptors (derived
  // from the pixels, as the published summer_patchnorm.npy rows are), placed 10 m apart
  // along a made-up northward line in UTM zone 32N, so that the map has lat / lon.
  void build_map() {
    const int64_t n = kMapTo - kMapFrom;
    MapContents c;
    c.manifest.model = MapModelKind::kNone;
    c.manifest.input.kind = MapInputKind::kPatchnorm;
    c.manifest.input.dim = 2048;
    c.manifest.seq_len = 5;
    c.manifest.utm_zone = 32;
    c.manifest.north = true;
    c.manifest.radius = 20;
    c.manifest.provenance = nlohmann::json::object();  // what the map command records; none here
    c.descriptors = test::nordland_patchnorm("summer").slice(0, kMapFrom, kMapTo).contiguous();
    c.positions = torch::zeros({n, 2}, torch::kFloat64);
    c.latlon = torch::zeros({n, 2}, torch::kFloat64);
    for (int64_t i = 0; i < n; ++i) {
      UtmPosition p;
      p.zone = 32;
      p.north = true;
      p.easting = 500000;
      p.northing = 7000000 + 10.0 * static_cast<double>(i);
      const LatLon ll = from_utm(p);
      c.positions[i][0] = p.easting;
      c.positions[i][1] = p.northing;
      c.latlon[i][0] = ll.lat;
      c.latlon[i][1] = ll.lon;
      c.names.push_back("summer/" + std::to_string(kMapFrom + i) + ".png");
    }
    c.seq_bounds = torch::tensor({int64_t{0}, n}, torch::kLong).repeat({n, 1});
    MapStaging staging(path("map"), false);
    staging.commit(std::move(c));
  }

  // What `localize --images` gives for winter frames [kDriveFrom, kDriveFrom + frames) as PNG
  // files in `folder`: each decoded by decode_image and localised in order.
  std::vector<LocalizedFrame> localize_pngs(int64_t frames, const std::string& folder = "winter") {
    fs::create_directories(path(folder));
    std::vector<std::string> files;
    for (int64_t i = 0; i < frames; ++i) {
      files.push_back(path(folder + "/" + std::to_string(kDriveFrom + i) + ".png"));
      EXPECT_TRUE(cv::imwrite(files.back(), frame(winter_, kDriveFrom + i)));
    }
    // The map has no calibration: the threshold is the drive's median confidence, so that about
    // half of its frames are accepted and the robot is lost and localised in turn.
    LocalizerOptions everything = localizer_options();
    everything.threshold = 1;
    Localizer first(path("map"), everything);
    std::vector<double> confidences;
    for (int64_t i = 0; i < frames; ++i) confidences.push_back(first.localize_image(decode_image(files[i]), files[i]).confidence);
    std::sort(confidences.begin(), confidences.end());
    threshold_ = confidences[confidences.size() / 2];
    Localizer localizer(path("map"), localizer_options());
    std::vector<LocalizedFrame> rows;
    for (int64_t i = 0; i < frames; ++i) rows.push_back(localizer.localize_image(decode_image(files[i]), files[i], stamp_of(i)));
    return rows;
  }

  // The options both sides run with (the node's flags below).
  LocalizerOptions localizer_options() const {
    LocalizerOptions o;
    o.precision = Precision::kFp32;
    o.threshold = threshold_;
    return o;
  }
  double threshold_ = 0.9;

  static double stamp_of(int64_t i) { return kFirstStamp + 0.1 * static_cast<double>(i); }

  // A raw mono8 message of winter frame kDriveFrom + i, stamped stamp_of(i).
  sensor_msgs::Image raw_frame(int64_t i) const {
    const cv::Mat f = frame(winter_, kDriveFrom + i);
    return test::raw_image(stamp_of(i), "mono8", static_cast<uint32_t>(f.cols), static_cast<uint32_t>(f.rows), 1,
                           std::vector<uint8_t>(f.data, f.data + f.total()));
  }

  // drive.bag: the first `frames` of the drive as raw mono8 images.
  void write_drive_bag(int64_t frames) const {
    test::TestBag bag(path("drive.bag"));
    for (int64_t i = 0; i < frames; ++i) bag.write(kTopic, raw_frame(i));
    bag.close();
  }

  // Starts the node on `master` (extra flags after the common ones), and waits until it
  // subscribed to the image topic.
  test::Process start_node(const test::RosMaster& master, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {SEQMATCHNET_BINARY, "ros", "--map", path("map"), "--image-topic", kTopic,
                                     "--precision", "fp32", "--threshold", fmt::format("{:.17g}", threshold_),
                                     "--queue", "1000", "--out", path("node.csv")};
    argv.insert(argv.end(), extra.begin(), extra.end());
    test::Process node = master.run(argv, "node.log");
    EXPECT_TRUE(master.wait_for_subscriber(kTopic, "/seqmatchnet", 60)) << node_log();
    return node;
  }

  // Listens for `count` matches, plays `bag`, and waits for both; the listener's file.
  std::string play(const test::RosMaster& master, const std::string& bag, int64_t count) {
    const std::string heard = path("heard.txt");
    test::Process listener = master.run({SEQMATCHNET_ROS_LISTENER, heard, std::to_string(count), "60"}, "listener.log");
    EXPECT_TRUE(master.wait_for_subscriber("/seqmatchnet/match", "/seqmatchnet_test_listener", 30));
    // Neither the node's nor the listener's subscription is a connection yet when the master
    // knows of it, and a message sent before its connection is lost: on a busy machine (the suite
    // runs two tests at once) a fixed --delay lost the first frames. So the bag plays once the
    // listener is connected to the node and the node to rosbag.
    for (int i = 0; i < 300 && !fs::exists(heard + ".connected"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_TRUE(fs::exists(heard + ".connected")) << "the listener was not connected to the node in 30 s";
    test::Process player =
        master.run({"rosbag", "play", "-q", "--delay", "1", "--wait-for-subscribers", bag}, "rosbag.log");
    EXPECT_EQ(player.wait(60), 0) << test::read_file((dir() / "graph" / "rosbag.log").string());
    EXPECT_EQ(listener.wait(60), 0);
    return heard;
  }

  std::string node_log() const { return test::read_file((dir() / "graph" / "node.log").string()); }

  // Stops the node with SIGTERM: exit 0, as a robot's launch file expects.
  void stop_node(test::Process& node) {
    node.signal(SIGTERM);
    EXPECT_EQ(node.wait(30), 0) << node_log();
    EXPECT_NE(node_log().find("stopped after "), std::string::npos) << node_log();
  }

  ImageStack summer_, winter_;
};

TEST_F(RosNode, MatchesPosesAndFixesOfABagPlayedToTheNodeEqualTheLocaliserOnTheSameFramesAsPngFiles) {
  constexpr int64_t kFrames = 60;
  build_map();
  const auto expected = localize_pngs(kFrames);
  write_drive_bag(kFrames);
  test::RosMaster master(dir() / "graph", test::free_local_port());
  ASSERT_TRUE(master.start()) << test::read_file((dir() / "graph" / "roscore.log").string());
  test::Process node = start_node(master);
  const std::string heard = play(master, path("drive.bag"), kFrames);
  stop_node(node);

  // The node's --out rows equal `localize --out` on the PNG files, column for column, but for what
  // says where a frame came from (name, time) and how long it took.
  const test::RunResult r = run(fmt::format("localize --map map --images winter --precision fp32 --threshold {:.17g} --out localize.csv",
                                            threshold_));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto node_rows = read_csv(path("node.csv")), localize_rows = read_csv(path("localize.csv"));
  ASSERT_EQ(node_rows.size(), static_cast<size_t>(kFrames)) << node_log();
  ASSERT_EQ(localize_rows.size(), static_cast<size_t>(kFrames)) << r.output;
  for (size_t i = 0; i < node_rows.size(); ++i) {
    ASSERT_EQ(node_rows[i].size(), localize_rows[i].size()) << "the same columns";
    for (const auto& [column, value] : localize_rows[i]) {
      if (column == "name" || column == "time" || column == "latency_ms") continue;
      EXPECT_EQ(node_rows[i].at(column), value) << "row " << i << ", column " << column;
    }
  }

  // Every match in order, with the image's stamp in the map frame, equal to the localiser's.
  const auto matches = heard_matches(heard);
  ASSERT_EQ(matches.size(), static_cast<size_t>(kFrames)) << node_log();
  int64_t localised = 0, accepted = 0;
  for (int64_t i = 0; i < kFrames; ++i) {
    expect_same_match(matches[i], expected[i], i);
    ros::Time t;
    t.fromSec(stamp_of(i));
    EXPECT_EQ(matches[i].stamp, fmt::format("{}.{:09d}", t.sec, t.nsec)) << i;
    EXPECT_EQ(matches[i].frame_id, "map");
    EXPECT_EQ(matches[i].name, std::string(kTopic) + "@" + matches[i].stamp) << i;
    localised += expected[i].state == LocalizerState::kLocalised;
    accepted += expected[i].accepted;
  }
  EXPECT_GT(accepted, kFrames / 4) << "about half the frames are accepted";
  EXPECT_GT(localised, 0);
  EXPECT_LT(localised, kFrames) << "the robot should be lost on some frames, localised on others";
  // A pose for every localised frame, at the matched place; a fix for every frame, NO_FIX while lost.
  const auto poses = lines_starting(heard, "pose");
  ASSERT_EQ(static_cast<int64_t>(poses.size()), localised);
  const auto fixes = lines_starting(heard, "fix");
  ASSERT_EQ(fixes.size(), static_cast<size_t>(kFrames));
  size_t pose = 0;
  for (int64_t i = 0; i < kFrames; ++i) {
    const auto f = words(fixes[i]);  // fix stamp frame_id status lat lon covariance_type
    EXPECT_EQ(f[1], matches[i].stamp) << i;
    if (expected[i].state != LocalizerState::kLocalised) {
      EXPECT_EQ(f[3], "-1") << i;
      continue;
    }
    EXPECT_EQ(f[3], "0") << i;
    EXPECT_EQ(std::stod(f[4]), expected[i].lat) << i;
    EXPECT_EQ(std::stod(f[5]), expected[i].lon) << i;
    const auto p = words(poses[pose++]);  // pose stamp frame_id x y xx xy yy zz
    EXPECT_EQ(p[1], matches[i].stamp) << i;
    EXPECT_EQ(std::stod(p[3]), expected[i].x) << i;
    EXPECT_EQ(std::stod(p[4]), expected[i].y) << i;
    EXPECT_GE(std::stod(p[5]), 100.0) << "at least (radius / 2)^2";
  }
}

TEST_F(RosNode, CompressedFramesEqualTheirPngFilesAndBadImagesAreSkippedUnderOneThrottledWarning) {
  constexpr int64_t kFrames = 30;
  build_map();
  const auto expected = localize_pngs(kFrames);
  // The frames as image_transport's png plugin publishes them: the bytes of the files the
  // localiser read. Then three bad images: truncated, a format neither jpeg nor png, and bytes
  // that say JPEG but are not.
  const std::string first = test::read_file(path("winter/" + std::to_string(kDriveFrom) + ".png"));
  {
    test::TestBag bag(path("compressed.bag"));
    for (int64_t i = 0; i < kFrames; ++i) {
      const std::string png = test::read_file(path("winter/" + std::to_string(kDriveFrom + i) + ".png"));
      bag.write(kTopic, test::compressed_image(stamp_of(i), "mono8; png compressed ", std::vector<uint8_t>(png.begin(), png.end())));
    }
    bag.write(kTopic, test::compressed_image(stamp_of(kFrames), "png", std::vector<uint8_t>(first.begin(), first.begin() + 40)));
    bag.write(kTopic, test::compressed_image(stamp_of(kFrames + 1), "tiff", std::vector<uint8_t>(first.begin(), first.end())));
    bag.write(kTopic, test::compressed_image(stamp_of(kFrames + 2), "jpeg", std::vector<uint8_t>(first.begin(), first.end())));
    bag.close();
  }
  test::RosMaster master(dir() / "graph", test::free_local_port());
  ASSERT_TRUE(master.start());
  test::Process node = start_node(master, {"--compressed"});
  const auto matches = heard_matches(play(master, path("compressed.bag"), kFrames + 3));
  ASSERT_TRUE(node.running()) << "a bad image must not stop the node:\n" << node_log();
  stop_node(node);

  ASSERT_EQ(matches.size(), static_cast<size_t>(kFrames + 3)) << node_log();
  for (int64_t i = 0; i < kFrames; ++i) expect_same_match(matches[i], expected[i], i);
  EXPECT_NE(matches[kFrames].error.find("cannot decode: truncated"), std::string::npos) << matches[kFrames].error;
  EXPECT_NE(matches[kFrames + 1].error.find("format 'tiff' names neither jpeg nor png"), std::string::npos);
  EXPECT_NE(matches[kFrames + 2].error.find("format 'jpeg' says JPEG, but the data does not start like one"),
            std::string::npos);
  for (int64_t i = kFrames; i < kFrames + 3; ++i) {
    EXPECT_EQ(matches[i].state, 2) << i;  // SKIPPED
    EXPECT_EQ(matches[i].reference, -1) << i;
  }
  // The three arrive within a second: one warning for the first, the others held back.
  EXPECT_EQ(test::count_of(node_log(), "skipped /camera/image_raw@"), 1u) << node_log();
}

TEST_F(RosNode, RawImagesOfAnotherEncodingOrSizeAreSkippedAndTheFramesAfterThemLocalised) {
  constexpr int64_t kFrames = 20;
  build_map();
  {
    test::TestBag bag(path("bad.bag"));
    for (int64_t i = 0; i < kFrames; ++i) {
      sensor_msgs::Image m = raw_frame(i);
      if (i == 8) m.encoding = "bayer_rggb8";
      if (i == 9) m.data.resize(m.data.size() - 64);  // a row short
      if (i == 10) m.step = m.width - 1;
      bag.write(kTopic, m);
    }
    bag.close();
  }
  test::RosMaster master(dir() / "graph", test::free_local_port());
  ASSERT_TRUE(master.start());
  test::Process node = start_node(master);
  const auto matches = heard_matches(play(master, path("bad.bag"), kFrames));
  stop_node(node);
  ASSERT_EQ(matches.size(), static_cast<size_t>(kFrames)) << node_log();
  EXPECT_NE(matches[8].error.find("encoding 'bayer_rggb8' is not supported"), std::string::npos) << matches[8].error;
  EXPECT_NE(matches[9].error.find("1984 bytes of data, expected step 64 x height 32 = 2048"), std::string::npos)
      << matches[9].error;
  EXPECT_NE(matches[10].error.find("step 63 is below width 64 x 1 bytes a pixel (mono8)"), std::string::npos)
      << matches[10].error;
  for (int64_t i = 0; i < kFrames; ++i) EXPECT_EQ(matches[i].state == 2, i >= 8 && i <= 10) << i;
  EXPECT_EQ(matches[kFrames - 1].window, 5) << "the window restarts after the bad frames and fills again";
  EXPECT_EQ(test::count_of(node_log(), "skipped /camera/image_raw@"), 1u) << node_log();
}

TEST_F(RosNode, AMasterKilledAndStartedAgainOnTheSamePortIsRegisteredWithAgain) {
  constexpr int64_t kFrames = 20;
  build_map();
  const auto expected = localize_pngs(kFrames);
  write_drive_bag(kFrames);
  test::RosMaster master(dir() / "graph", test::free_local_port());
  ASSERT_TRUE(master.start());
  test::Process node = start_node(master);
  master.stop(SIGKILL);  // rosmaster and rosout die with it: the node's registrations are gone
  for (int i = 0; i < 100 && node_log().find("lost the ROS master") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_NE(node_log().find("lost the ROS master at " + master.uri()), std::string::npos) << node_log();
  ASSERT_TRUE(node.running()) << node_log();
  ASSERT_TRUE(master.start());
  // The new master learns of the node's subscription only from the node itself.
  ASSERT_TRUE(master.wait_for_subscriber(kTopic, "/seqmatchnet", 30)) << node_log();
  const auto matches = heard_matches(play(master, path("drive.bag"), kFrames));
  stop_node(node);
  EXPECT_NE(node_log().find("the ROS master at " + master.uri() + " is back"), std::string::npos) << node_log();
  ASSERT_EQ(matches.size(), static_cast<size_t>(kFrames)) << node_log();
  for (int64_t i = 0; i < kFrames; ++i) expect_same_match(matches[i], expected[i], i);
}

TEST_F(RosNode, ADamagedMapOrBadFlagIsOneLineAndExitCodeTwoBeforeAnyMasterIsNeeded) {
  test::expect_user_error(run("ros --map nowhere --image-topic /camera/image_raw"), {"nowhere"});
  test::expect_user_error(run("ros --map nowhere --image-topic 'camera image'"),
                          {"ros.image_topic: expected a ROS topic name", "'camera image'"});
  test::expect_user_error(run("ros --map nowhere --image-topic /c robot1"), {"ros.remappings", "'robot1'"});
}

}  // namespace
}  // namespace seqmatchnet
