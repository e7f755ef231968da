// `seqmatchnet map` and `localize` with the real binary: the repository's Nordland frames as PNG folders
// (summer the map, winter the robot), global search equal to `match --online`, tracking at least
// as good, the calibrated precision on another stretch; every bad input a line or a skipped row,
// and --follow stopped by SIGTERM with its rows intact.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "seqmatchnet/data/io/matrix_io.h"
#include "tests/support/cli_run.h"
#include "tests/support/nordland_traversal.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

class CliLocalize : public test::TempFolderTest {
 protected:
  CliLocalize() : TempFolderTest("cli_localize_") {}
  test::RunResult run(const std::string& args) const { return test::run_seqmatchnet_in(dir(), args); }
};

// The rows of a localize CSV, each split into its columns (no quoted commas in these names).
std::vector<std::vector<std::string>> csv_rows(const std::string& file) {
  std::istringstream in(test::read_file(file));
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

// Frame i's PNG as test::write_nordland_pngs names it.
std::string png_name(int64_t i) {
  char name[16];
  std::snprintf(name, sizeof(name), "%04lld.png", static_cast<long long>(i));
  return name;
}

int column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// What the done-when of the robot's localiser asks, from PNG folders end to end.
TEST_F(CliLocalize, NordlandGlobalIsMatchOnlineTrackingIsNoWorseAndCalibrationHolds) {
  test::write_nordland_traversal("summer", 0, 1800, dir() / "summer", "summer_png");
  test::write_nordland_traversal("winter", 100, 900, dir() / "winter_calibration", "winter_calibration_png");
  test::write_nordland_pngs("winter", 900, 1800, dir() / "winter_png");
  test::RunResult r = run("map --reference summer --radius 2 --calibrate winter_calibration --target-precision 0.95 "
                          "--precision fp32 --out map");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "wrote the map map (1800 frames, model none, 2048-D, L = 5)")) << r.output;
  const nlohmann::json manifest = nlohmann::json::parse(test::read_file(path("map/manifest.json")));
  const double target = 0.95;

  // Global search, fp32, against match --online on the same PNGs.
  r = run("localize --map map --images winter_png --search global --precision fp32 --out global.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("match --reference-images summer_png --query-images winter_png --online --top-k 1 --precision fp32 "
          "--out online.npy");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Matrix<float> online = read_descriptor_matrix(path("online_distances.npy"));
  const Matrix<double> online_index = read_position_matrix(path("online.npy"));
  r = run("localize --map map --images winter_png --search track --precision fp32 --out track.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  int right[2] = {0, 0};
  for (const char* mode : {"global", "track"}) {
    const auto rows = csv_rows(path(std::string(mode) + ".csv"));
    ASSERT_EQ(rows.size(), 901u) << mode;
    const auto& h = rows[0];
    const int frame = column(h, "frame"), reference = column(h, "reference"), distance = column(h, "distance"),
              accepted_column = column(h, "accepted"), state = column(h, "state"), name = column(h, "name");
    int accepted = 0, accepted_right = 0;
    const bool global = std::string(mode) == "global";
    for (size_t i = 1; i < rows.size(); ++i) {
      const auto& row = rows[i];
      const int64_t j = static_cast<int64_t>(i) - 1;
      ASSERT_EQ(std::stoll(row[frame]), j);
      ASSERT_NE(row[state], "skipped");
      const int64_t ref = std::stoll(row[reference]);
      const int64_t truth = 900 + j;  // the PNG 0900.png.. is winter frame 900..
      EXPECT_EQ(row[name], png_name(truth));
      if (global) {
        EXPECT_EQ(ref, static_cast<int64_t>(online_index(j, 0))) << "frame " << j;
        EXPECT_EQ(std::stof(row[distance]), online(j, 0)) << "frame " << j;
      }
      const bool ok = std::abs(ref - truth) <= 2;
      right[!global] += ok;
      if (row[accepted_column] == "1") {
        ++accepted;
        accepted_right += ok;
      }
    }
    ASSERT_GT(accepted, 100) << mode;
    const double precision = static_cast<double>(accepted_right) / accepted;
    std::printf("--search %s: Recall@1 %.3f, %d of 900 accepted at the threshold %.4f, precision %.3f (target %.2f)\n", mode,
                right[!global] / 900.0, accepted, manifest["calibration"][mode]["threshold"].get<double>(), precision,
                target);
    EXPECT_GE(precision, target - 0.05) << mode;
  }
  EXPECT_GE(right[1], right[0]) << "tracking's Recall@1 below global's";
}

TEST_F(CliLocalize, EveryBadInputIsOneLineOrASkippedRow) {
  test::write_nordland_traversal("summer", 0, 120, dir() / "summer", "summer_png");
  ASSERT_EQ(run("map --reference summer --radius 2 --out map").exit_code, 0);
  // An unreadable frame in the middle: its own row, the run goes on and the window restarts.
  test::write_nordland_pngs("winter", 20, 40, dir() / "frames");
  write_file("frames/0030.png", "\x89PNG\r\n\x1a\n truncated");
  test::RunResult r = run("localize --map map --images frames --out rows.csv --top-k 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::contains(r.output, "20 frames (1 skipped)")) << r.output;
  const auto rows = csv_rows(path("rows.csv"));
  ASSERT_EQ(rows.size(), 21u);
  const auto& h = rows[0];
  EXPECT_EQ(rows[11][column(h, "state")], "skipped");
  EXPECT_TRUE(test::contains(rows[11][column(h, "error")], "0030.png")) << rows[11][column(h, "error")];
  EXPECT_EQ(rows[12][column(h, "window")], "1");
  EXPECT_EQ(rows[12][column(h, "name")], "0031.png");
  EXPECT_FALSE(rows[12][column(h, "top2_reference")].empty());
  // The map uncalibrated: nothing accepted, and the log says why.
  EXPECT_TRUE(test::contains(r.output, "not calibrated")) << r.output;
  // Frames of another size are resized to the map's, said once.
  fs::create_directories(path("large"));
  for (int i = 20; i < 26; ++i) {
    cv::Mat large;
    cv::resize(cv::imread(path("frames/" + png_name(i)), cv::IMREAD_UNCHANGED), large, cv::Size(128, 64));
    ASSERT_TRUE(cv::imwrite(path("large/" + png_name(i)), large));
  }
  r = run("localize --map map --images large --out large.csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::count_of(r.output, "frames are 128x64, the map's 64x32: resized to the map's size"), 1u) << r.output;
  EXPECT_EQ(csv_rows(path("large.csv")).size(), 7u);

  // Descriptors of another dimension: one line, no output written.
  write_matrix(path("q512.npy"), Matrix<float>(10, 512, 0.5f));
  test::expect_user_error(run("localize --map map --descriptors q512.npy --out bad.csv"),
                          {"q512.npy: 512-D descriptors, the map takes 2048-D"});
  EXPECT_FALSE(fs::exists(path("bad.csv")));
  // A damaged map, and a folder that is not one.
  fs::copy(path("map"), path("damaged"), fs::copy_options::recursive);
  {
    std::fstream f(path("damaged/descriptors.npy"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4000);
    f.put('\x01');
  }
  test::expect_user_error(run("localize --map damaged --images frames --out bad.csv"),
                          {"damaged/descriptors.npy: damaged: its SHA-256 is not the manifest's"});
  fs::remove(path("damaged/manifest.json"));
  test::expect_user_error(run("localize --map damaged --images frames --out bad.csv"),
                          {"damaged/: no manifest.json (expected a map bundle written by `seqmatchnet map`)"});
  EXPECT_FALSE(fs::exists(path("bad.csv")));
  // Map inputs: a traversal folder that is not one, a model that does not fit, an occupied --out.
  test::expect_user_error(run("map --reference frames --out map2"), {"frames/: no traversal.yaml"});
  test::expect_user_error(run("map --reference summer --out map"), {"map/: holds a map already (give --overwrite to replace it)"});
  test::expect_user_error(run("map --reference summer --model q512.npy --out map3"), {"q512.npy"});
  EXPECT_FALSE(fs::exists(path("map3")));
  // A map of descriptors made elsewhere cannot take images.
  write_matrix(path("r.npy"), Matrix<float>(30, 16, 0.25f));
  write_matrix(path("p.npy"), Matrix<double>(30, 1, 1.0));
  ASSERT_EQ(run("map --descriptors r.npy --positions p.npy --out dmap").exit_code, 0);
  test::expect_user_error(run("localize --map dmap --images frames --out bad.csv"),
                          {"the map was built from descriptors made elsewhere: give --descriptors"});
  r = run("localize --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--map", "--images", "--follow", "--descriptors", "--search", "--precision", "--out"}) {
    EXPECT_TRUE(test::contains(r.output, option)) << option;
  }
}

TEST_F(CliLocalize, FollowStopsOnSigtermWithEveryRowWritten) {
  test::write_nordland_traversal("summer", 0, 120, dir() / "summer", "summer_png");
  ASSERT_EQ(run("map --reference summer --radius 2 --out map").exit_code, 0);
  test::write_nordland_pngs("winter", 20, 60, dir() / "later");
  fs::create_directories(path("live"));
  const std::string log_file = path("follow.txt");
  const pid_t child = test::start_seqmatchnet_in(
      dir(), log_file, {"localize", "--map", "map", "--images", "live", "--follow", "--out", "live.jsonl"});
  ASSERT_GE(child, 0);
  // A camera: one frame every 20 ms, each renamed into the folder once written.
  for (int i = 20; i < 60; ++i) {
    const std::string name = png_name(i);
    fs::copy_file(dir() / "later" / name, dir() / "staging.png", fs::copy_options::overwrite_existing);
    fs::rename(dir() / "staging.png", dir() / "live" / name);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Wait (at most 60 s) for the 40 rows, then stop it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (test::count_of(test::read_file(path("live.jsonl")), "\n") < 40 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::optional<int> stopped = test::stop_and_wait(child, SIGTERM, 30);
  ASSERT_TRUE(stopped.has_value()) << "localize --follow did not stop within 30 s of SIGTERM";
  const int status = *stopped;
  const std::string log = test::read_file(log_file);
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 0) << log;
  EXPECT_TRUE(test::contains(log, "40 frames (0 skipped)")) << log;
  std::istringstream lines(test::read_file(path("live.jsonl")));
  int64_t n = 0;
  for (std::string line; std::getline(lines, line); ++n) {
    const nlohmann::json row = nlohmann::json::parse(line);  // every line whole
    EXPECT_EQ(row["frame"], n);
    EXPECT_EQ(row["name"], png_name(20 + n));
  }
  EXPECT_EQ(n, 40);
}

}  // namespace
}  // namespace seqmatchnet
