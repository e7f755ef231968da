// `seqmatchnet match` as a user runs it: the match confidence written
// beside --top-k and --online output, and --velocities (a query driven faster than the map).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/npy.h"

namespace seqmatchnet {
namespace cli_match_test {

namespace fs = std::filesystem;

class CliMatch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("seqmatchnet_cli_match_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  // Runs the binary with `args` in `dir`; returns the exit code, output in `log`.
  int run(const std::string& args, std::string* log) {
    const fs::path out = dir / "output.txt";
    const std::string cmd = "cd '" + dir.string() + "' && '" SEQMATCHNET_BINARY "' " + args + " > '" + out.string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    std::ifstream in(out);
    *log = std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // The confidence by its definition from a ranked list: best distance over the first distance
  // of a frame farther than `radius` (in frame indices) from the best, else over the last one.
  static float expected_confidence(const Matrix<int64_t>& idx, const Matrix<float>& dist, int64_t j, double radius) {
    float rival = dist(j, idx.cols - 1);
    for (int64_t c = 1; c < idx.cols; ++c) {
      if (std::abs(static_cast<double>(idx(j, c) - idx(j, 0))) > radius) {
        rival = dist(j, c);
        break;
      }
    }
    return std::min(1.0F, dist(j, 0) / rival);
  }

  fs::path dir;
};

TEST_F(CliMatch, WritesTheConfidenceOfTopKAndOnlineMatchesAndMatchesAtSeveralVelocities) {
  std::string log;
  {
    std::ofstream cfg(dir / "synth.yaml");
    cfg << "data:\n  synthetic: {seed: 5, reference_frames: 400, dim: 16, positions: frames,"
           " query_speed_min: 1.4, query_speed_max: 1.6}\n";
  }
  ASSERT_EQ(run("synth synth.yaml --out route", &log), 0) << log;
  const std::string inputs = "match --reference route/reference_descriptors.npy --query route/query_descriptors.npy ";
  // With K = 100 the written lists are the ones the confidence is read off.
  ASSERT_EQ(run(inputs + "--top-k 100 --radius 4 --out all.npy", &log), 0) << log;
  ASSERT_EQ(run(inputs + "--top-k 3 --radius 4 --out top.npy", &log), 0) << log;
  EXPECT_NE(log.find("top_confidence.npy"), std::string::npos) << log;
  const Matrix<int64_t> idx = read_npy_int64((dir / "all.npy").string());
  const Matrix<float> dist = read_descriptor_matrix((dir / "all_distances.npy").string());
  const Matrix<float> conf = read_descriptor_matrix((dir / "top_confidence.npy").string());
  const Matrix<float> conf_all = read_descriptor_matrix((dir / "all_confidence.npy").string());
  ASSERT_EQ(conf.rows, idx.rows);
  ASSERT_EQ(conf.cols, 1);
  EXPECT_EQ(read_npy_int64((dir / "top.npy").string()).cols, 3);
  for (int64_t j = 0; j < idx.rows; ++j) {
    ASSERT_NEAR(conf(j, 0), expected_confidence(idx, dist, j, 4), 1e-6) << "query " << j;
    ASSERT_EQ(conf(j, 0), conf_all(j, 0)) << "query " << j;  // K does not change the confidence
    ASSERT_GT(conf(j, 0), 0.0F);
    ASSERT_LE(conf(j, 0), 1.0F);
  }
  // Online: written beside its top-K too, as many rows as query frames, finite after warm-up.
  ASSERT_EQ(run(inputs + "--online --top-k 2 --radius 4 --out online.npy", &log), 0) << log;
  const Matrix<float> online_conf = read_descriptor_matrix((dir / "online_confidence.npy").string());
  ASSERT_EQ(online_conf.rows, idx.rows);
  for (int64_t j = 0; j < online_conf.rows; ++j) EXPECT_LE(online_conf(j, 0), 1.0F) << j;

  // The query drives ~1.5x faster: slopes 1.5 and 2 bring the best match closer to the truth.
  ASSERT_EQ(run(inputs + "--top-k 1 --velocities 1,1.5,2 --out fast.npy", &log), 0) << log;
  EXPECT_NE(log.find("\"velocities\":[1.0,1.5,2.0]"), std::string::npos) << log;
  const Matrix<double> fast = read_position_matrix((dir / "fast.npy").string());
  const Matrix<double> truth = read_position_matrix((dir / "route/query_positions.npy").string());
  int64_t near_diagonal = 0, near_fast = 0;
  for (int64_t j = 0; j < idx.rows; ++j) {
    near_diagonal += std::abs(static_cast<double>(idx(j, 0)) - truth(j, 0)) <= 2 ? 1 : 0;
    near_fast += std::abs(fast(j, 0) - truth(j, 0)) <= 2 ? 1 : 0;
  }
  EXPECT_GT(near_fast, near_diagonal) << near_fast << " vs " << near_diagonal << " of " << idx.rows;
  // The matrix with velocities, and a bad list named by its option.
  ASSERT_EQ(run(inputs + "--velocities 1,2 --out matrix.npy", &log), 0) << log;
  EXPECT_EQ(read_descriptor_matrix((dir / "matrix.npy").string()).rows, 400);
  EXPECT_NE(run(inputs + "--velocities 1,0 --out bad.npy", &log), 0);
  EXPECT_NE(log.find("--velocities: expected"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad.npy"));
}

}  // namespace cli_match_test
}  // namespace seqmatchnet
