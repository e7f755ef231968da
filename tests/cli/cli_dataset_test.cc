// `seqmatchnet dataset` as a user runs it: a folder of frames and a GPS track (CSV with lat/lon
// and times) become a traversal folder with UTM positions, subsampled by distance and split at a
// time gap; two folders become an experiment file that train takes as it is, and the authors'
// .db struct that their reader (and ours) reads back; bad input is one line and writes nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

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
  const test::RunResult s = run("dataset --images summer --positions summer.csv --out route/summer");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("route/summer: 40 frames in 1 sequences (0 of 40 dropped), UTM zone 32N"), std::string::npos)
      << s.output;
  const test::RunResult w = run("dataset --images winter --positions winter.csv --out route/winter --gap-seconds 30");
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
  const test::RunResult sparse = run("dataset --images summer --positions summer.csv --out route/sparse --every-metres 12");
  ASSERT_EQ(sparse.exit_code, 0) << sparse.output;
  EXPECT_NE(sparse.output.find("14 frames in 1 sequences (26 of 40 dropped)"), std::string::npos) << sparse.output;

  // An experiment file that train takes as it is (radii in metres).
  const test::RunResult stub = run("dataset --config-stub route.yaml --reference route/summer --query route/winter");
  ASSERT_EQ(stub.exit_code, 0) << stub.output;
  const std::string yaml = test::read_file(path("route.yaml"));
  EXPECT_NE(yaml.find("reference: {traversal: route/summer}"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("radius: {eval: 25, train_positive: 10, train_negative: 25}"), std::string::npos) << yaml;
  const test::RunResult trained =
      run("train route.yaml --set train.epochs=1 --set train.seq_len=3 --set eval.seq_len=3 "
          "--set 'data.describe.size=[32, 16]' --set data.describe.cache=cache --out run");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_TRUE(fs::exists(path("run/checkpoints/best.pt")));

  // The authors' struct: our reader gets every field back.
  const test::RunResult db = run("dataset --release-db release/route_test.db --reference route/summer --query route/winter "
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

TEST_F(CliDataset, BadInputIsOneLineAndWritesNothing) {
  write_drive("summer", 10, -1, 1.0);
  std::string csv = test::read_file(path("summer.csv"));
  csv.replace(csv.find("63.43"), 5, "95.43");
  write_file("bad_lat.csv", csv);
  test::expect_user_error(run("dataset --images summer --positions bad_lat.csv --out route/x"), {"bad_lat.csv: line 2"});
  EXPECT_FALSE(fs::exists(path("route/x")));
  test::expect_user_error(run("dataset --images summer --positions none.csv --out route/x"), {"none.csv"});
  write_file("track.kml", "<kml/>");
  test::expect_user_error(run("dataset --images summer --positions track.kml --out route/x"), {"expected a .csv or .gpx track"});
  test::expect_user_error(run("dataset --images summer --out route/x"), {"no EXIF GPS position"});
  test::expect_user_error(run("dataset --config-stub s.yaml --reference route/none --query route/none"), {"route/none"});
  EXPECT_FALSE(fs::exists(path("s.yaml")));
  // Two drives in different UTM zones.
  ASSERT_EQ(run("dataset --images summer --positions summer.csv --out route/a").exit_code, 0);
  ASSERT_EQ(run("dataset --images summer --positions summer.csv --out route/b --utm-zone 31").exit_code, 0);
  test::expect_user_error(run("dataset --release-db r.db --reference route/a --query route/b"),
                          {"UTM zone 31N, expected 32N like route/a/"});
  EXPECT_FALSE(fs::exists(path("r.db")));
  // A traversal folder with files of its own besides.
  write_file("t.yaml", "data:\n  source: files\n  reference: {traversal: route/a, positions: p.npy}\n"
                       "  query: {traversal: route/a}\n");
  test::expect_user_error(run("train t.yaml --out t"), {"data.reference.positions: expected no file with traversal"});
}

}  // namespace cli_dataset_test
}  // namespace seqmatchnet
