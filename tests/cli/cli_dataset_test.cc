// `seqmatchnet dataset` as a user runs it: a folder of frames and a GPS track (CSV with lat/lon
// and times) become a traversal folder with UTM positions, subsampled by distance and split at a
// time gap; two folders become an experiment file that train takes as it is, and the authors'
// .db struct that their reader (and ours) reads back; bad input is one line and writes nothing.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/release/db_struct.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/data/route/utm.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_dataset_test {

namespace fs = std::filesystem;

class CliDataset : public test::TempFolderTest {
 protected:
  CliDataset() : TempFolderTest("cli_dataset_") {}

  test::RunResult run(const std::string& args) { return test::run_seqmatchnet_in(dir(), args); }

  // n frames (textured 32 x 16 grey PNGs, frame i shifted by i) in `folder`, and a CSV track
  // putting frame i 5 m north of frame i - 1 from (63.43 N, 10.40 E), one fix a second, with a
  // `gap_after` frame followed by a 100 s stop (none when -1).
  void write_drive(const std::string& folder, int n, int gap_after, double brightness) {
    fs::create_directories(path(folder));
    std::ofstream csv(path(folder + ".csv"));
    csv << "image,lat,lon,t\n";
    double t = 0;
    for (int i = 0; i < n; ++i) {
      cv::Mat im(16, 32, CV_8UC1);
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x)
          im.at<uint8_t>(y, x) = static_cast<uint8_t>(std::min(255.0, brightness * ((x * 7 + y * 13 + i * 11) % 200)));
      cv::imwrite(path(folder + "/" + std::to_string(i) + ".png"), im);
      csv << fmt::format("{}.png,{:.8f},10.40,{}\n", i, 63.43 + i * 5.0 / 111194.9, t);
      t += (i == gap_after) ? 100.0 : 1.0;
    }
  }
};

TEST_F(CliDataset, FramesAndATrackBecomeATraversalFolderAStubAndADb) {
  write_drive("summer", 40, -1, 1.0);
  write_drive("winter", 40, 19, 0.8);
  const test::RunResult s = run("dataset images --images summer --positions summer.csv --out route/summer");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("route/summer: 40 frames in 1 sequences (0 of 40 dropped), UTM zone 32N"), std::string::npos)
      << s.output;
  const test::RunResult w = run("dataset images --images winter --positions winter.csv --out route/winter --gap-seconds 30");
  ASSERT_EQ(w.exit_code, 0) << w.output;
  EXPECT_NE(w.output.find("40 frames in 2 sequences"), std::string::npos) << w.output;

  const TraversalFolder summer = read_traversal_folder(path("route/summer"));
  EXPECT_EQ(summer.zone, 32);
  EXPECT_TRUE(summer.projected);
  const Matrix<double> positions = read_traversal_positions(summer);
  const UtmPosition third = to_utm(63.43 + 3 * 5.0 / 111194.9, 10.40, 32);
  EXPECT_NEAR(positions(3, 0), third.easting, 1e-3);
  EXPECT_NEAR(positions(3, 1), third.northing, 1e-3);
  EXPECT_NEAR(positions(3, 1) - positions(2, 1), 5.0, 0.05);
  const auto bounds = read_traversal_seq_bounds(read_traversal_folder(path("route/winter")));
  EXPECT_EQ(bounds[19], (std::pair<int64_t, int64_t>{0, 20}));
  EXPECT_EQ(bounds[20], (std::pair<int64_t, int64_t>{20, 40}));

  // Every 12 m: frames 5 m apart keep 0, 3, 6, ... (15 m >= 12 m).
  const test::RunResult sparse = run("dataset images --images summer --positions summer.csv --out route/sparse --every-metres 12");
  ASSERT_EQ(sparse.exit_code, 0) << sparse.output;
  EXPECT_NE(sparse.output.find("14 frames in 1 sequences (26 of 40 dropped)"), std::string::npos) << sparse.output;

  // An experiment file that train takes as it is (radii in metres). A 195 m drive is too short for
  // the default splits by distance (test CliDataset.AVideoAndAFolderBecomeAStubWithDisjointSplitsThatTrains).
  test::expect_user_error(run("dataset stub --out route.yaml --reference route/summer --query route/winter"),
                          {"route/summer/: the val split (10 % of the 195 m route, less the 10 m gap) holds no 5 "
                           "consecutive frames (at most 2)"});
  EXPECT_FALSE(fs::exists(path("route.yaml")));
  const test::RunResult stub =
      run("dataset stub --out route.yaml --reference route/summer --query route/winter --splits none");
  ASSERT_EQ(stub.exit_code, 0) << stub.output;
  EXPECT_NE(stub.output.find("no splits (--splits none)"), std::string::npos) << stub.output;
  const YAML::Node yaml = YAML::LoadFile(path("route.yaml"));
  EXPECT_EQ(yaml["data"]["reference"]["traversal"].as<std::string>(), "route/summer");
  EXPECT_EQ(yaml["data"]["query"]["traversal"].as<std::string>(), "route/winter");
  EXPECT_EQ(yaml["data"]["radius"]["eval"].as<double>(), 25);
  EXPECT_EQ(yaml["data"]["radius"]["train_positive"].as<double>(), 10);
  EXPECT_EQ(yaml["data"]["radius"]["train_negative"].as<double>(), 25);
  EXPECT_FALSE(yaml["data"]["splits"]) << "--splits none writes no splits";
  // Only what the stub sets is in the file: every other key keeps its default.
  EXPECT_FALSE(yaml["model"]) << test::read_file(path("route.yaml"));
  const test::RunResult trained =
      run("train route.yaml --set train.epochs=1 --set train.seq_len=3 --set eval.seq_len=3 "
          "--set 'data.describe.size=[32, 16]' --set data.describe.cache=cache --out run");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_TRUE(fs::exists(path("run/checkpoints/best.pt")));

  // The authors' struct: our reader gets every field back.
  const test::RunResult db = run("dataset db --out release/route_test.db --reference route/summer --query route/winter "
                                 "--split test --name route");
  ASSERT_EQ(db.exit_code, 0) << db.output;
  const DbStruct d = read_db_struct(path("release/route_test.db"));
  EXPECT_EQ(d.which_set, "test");
  EXPECT_EQ(d.dataset, "route");
  EXPECT_EQ(d.num_images, 40);
  EXPECT_EQ(d.num_queries, 40);
  EXPECT_DOUBLE_EQ(d.pos_dist_thr, 25);
  EXPECT_DOUBLE_EQ(d.non_triv_pos_dist_sq_thr, 100);
  EXPECT_EQ(d.db_image_fns.front(), read_traversal_images(summer).front());
  EXPECT_NEAR(d.utm_db(3, 0), positions(3, 0), 1e-9);
  EXPECT_TRUE(fs::exists(path("release/imageNamesFiles/route_query_imageNames.txt")));
  EXPECT_TRUE(fs::exists(path("release/seqBoundsFiles/route_query_seqBounds.txt")));
}

// A dash-cam drive (an MJPG video at 4 fps, 2.5 m a frame, with a GPS log of 2 Hz fixes and the
// video's start on the log's clock) and a folder of frames of the same 747 m become two traversal
// folders, the video's frames written out; the stub of the two has disjoint train, val and test
// splits cut by distance, and trains as it is.
TEST_F(CliDataset, AVideoAndAFolderBecomeAStubWithDisjointSplitsThatTrains) {
  // Frame k of the route, 5 k metres north of the start: 64 x 32 grey, a texture shifted by k.
  const auto frame = [](int k) {
    cv::Mat im(32, 64, CV_8UC1);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 64; ++x) im.at<uint8_t>(y, x) = static_cast<uint8_t>(((x * 7 + y * 13 + k * 11) % 200) + 20);
    return im;
  };
  const auto lat_of = [](int k) { return fmt::format("{:.9f}", 63.43 + k * 5.0 / 111194.9); };
  fs::create_directories(path("summer"));
  {
    std::ofstream csv(path("summer.csv"));
    csv << "image,lat,lon,t\n";
    for (int k = 0; k < 150; ++k) {
      cv::imwrite(path("summer/" + std::to_string(k) + ".png"), frame(k));
      csv << k << ".png," << lat_of(k) << ",10.40," << k << "\n";
    }
  }
  {
    cv::VideoWriter video(path("drive.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 4.0, cv::Size(64, 32), false);
    ASSERT_TRUE(video.isOpened());
    for (int f = 0; f < 300; ++f) video.write(frame(f / 2));  // the route's frame k twice, at 5 k and 5 k + 2.5 m
    std::ofstream gps(path("drive.csv"));
    gps << "lat,lon,t\n";
    for (int k = 0; k < 150; ++k) gps << lat_of(k) << ",10.40," << fmt::format("{:.1f}", 1000 + 0.5 * k) << "\n";
  }
  ASSERT_EQ(run("dataset images --images summer --positions summer.csv --out route/summer").exit_code, 0);
  // Every 5 m: frames 0, 2, 4, ... (on the fixes, 5.01 m apart; the frames between lie half way);
  // the last frame, at 1074.75 s, is after the last fix.
  const test::RunResult w =
      run("dataset images --images drive.avi --positions drive.csv --start-time 1000 --every-metres 5 --out route/winter");
  ASSERT_EQ(w.exit_code, 0) << w.output;
  EXPECT_NE(w.output.find("route/winter: 150 frames in 1 sequences (150 of 300 dropped)"), std::string::npos) << w.output;
  const TraversalFolder winter = read_traversal_folder(path("route/winter"));
  const std::vector<std::string> images = read_traversal_images(winter);
  ASSERT_EQ(images.size(), 150u);
  EXPECT_EQ(images[0], "frames/000000.png");
  EXPECT_EQ(images[7], "frames/000014.png");
  EXPECT_EQ(std::distance(fs::directory_iterator(path("route/winter/frames")), fs::directory_iterator{}), 150);
  EXPECT_NE(test::read_file(path("route/winter/traversal.yaml")).find("frames_folder: written"), std::string::npos);
  // The decoded frame as it is (OpenCV's FFmpeg reader gives the grey video as BGR).
  const cv::Mat seventh = cv::imread(path("route/winter/frames/000014.png"), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(seventh.size(), cv::Size(64, 32));
  EXPECT_LT(cv::norm(seventh, frame(7), cv::NORM_L1) / (64 * 32), 8.0) << "not the video's frame 14 (route frame 7)";
  // Written again, the folder's own frames are replaced.
  ASSERT_EQ(run("dataset images --images drive.avi --positions drive.csv --start-time 1000 --every-metres 5 --out route/winter")
                .exit_code,
            0);

  // 747 m: train below 523 m, val from 533 m (after the 10 m gap) below 597 m, test from 607 m.
  const test::RunResult stub = run("dataset stub --out route.yaml --reference route/summer --query route/winter");
  ASSERT_EQ(stub.exit_code, 0) << stub.output;
  EXPECT_NE(stub.output.find("train 105 + 105 (0-523 m) val 13 + 13 (523-597 m) test 28 + 28 (597-747 m)"),
            std::string::npos)
      << stub.output;
  const YAML::Node splits = YAML::LoadFile(path("route.yaml"))["data"]["splits"];
  const auto ranges = [&](const char* split, const char* side) { return splits[split][side].as<std::vector<int64_t>>(); };
  EXPECT_EQ(ranges("train", "reference"), (std::vector<int64_t>{0, 105}));
  EXPECT_EQ(ranges("train", "query"), (std::vector<int64_t>{0, 105}));
  EXPECT_EQ(ranges("val", "reference"), (std::vector<int64_t>{107, 120}));
  EXPECT_EQ(ranges("val", "query"), (std::vector<int64_t>{107, 120}));
  EXPECT_EQ(ranges("test", "reference"), (std::vector<int64_t>{122, 150}));
  EXPECT_EQ(ranges("test", "query"), (std::vector<int64_t>{122, 150}));
  const test::RunResult trained = run("train route.yaml --set train.epochs=1 --set train.seq_len=3 --set eval.seq_len=3 "
                                      "--set data.describe.cache=cache --out run");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  const std::string metrics = test::read_file(path("run/metrics.json"));
  for (const char* part : {"\"val\"", "\"test\"", "\"metric\": \"val_pr_auc\""}) {
    EXPECT_NE(metrics.find(part), std::string::npos) << part << " not in " << metrics.substr(0, 400);
  }
}

TEST_F(CliDataset, BadInputIsOneLineAndWritesNothing) {
  write_drive("summer", 10, -1, 1.0);
  std::string csv = test::read_file(path("summer.csv"));
  csv.replace(csv.find("63.43"), 5, "95.43");
  write_file("bad_lat.csv", csv);
  test::expect_user_error(run("dataset images --images summer --positions bad_lat.csv --out route/x"), {"bad_lat.csv: line 2"});
  EXPECT_FALSE(fs::exists(path("route/x")));
  test::expect_user_error(run("dataset images --images summer --positions none.csv --out route/x"), {"none.csv"});
  write_file("track.kml", "<kml/>");
  test::expect_user_error(run("dataset images --images summer --positions track.kml --out route/x"), {"expected a .csv or .gpx track"});
  test::expect_user_error(run("dataset images --images summer --out route/x"), {"no EXIF GPS position"});
  test::expect_user_error(run("dataset stub --out s.yaml --reference route/none --query route/none"), {"route/none"});
  EXPECT_FALSE(fs::exists(path("s.yaml")));
  // Two drives in different UTM zones.
  ASSERT_EQ(run("dataset images --images summer --positions summer.csv --out route/a").exit_code, 0);
  ASSERT_EQ(run("dataset images --images summer --positions summer.csv --out route/b --utm-zone 31").exit_code, 0);
  test::expect_user_error(run("dataset db --out r.db --reference route/a --query route/b"),
                          {"UTM zone 31N, expected 32N like route/a/"});
  EXPECT_FALSE(fs::exists(path("r.db")));
  // A traversal folder with files of its own besides.
  write_file("t.yaml", "data:\n  source: files\n  reference: {traversal: route/a, positions: p.npy}\n"
                       "  query: {traversal: route/a}\n");
  test::expect_user_error(run("train t.yaml --out t"), {"data.reference.positions: expected no file with traversal"});
}

}  // namespace cli_dataset_test
}  // namespace seqmatchnet
