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

// A checkpoint's (or its export's) training run evaluated at radius 3: without --radius, match's
// confidence is at 3 and says so; a --radius that differs is used, with a warning.
TEST_F(CliMatch, TakesTheConfidenceRadiusFromTheModelsRunConfig) {
  std::string log;
  {
    std::ofstream cfg(dir / "train.yaml");
    cfg << "data:\n  synthetic: {seed: 5, reference_frames: 300, dim: 16, positions: frames}\n"
           "  splits:\n    train: {reference: [0, 200], query: [0, 200]}\n"
           "    val: {reference: [210, 290], query: [210, 290]}\n"
           "  radius: {eval: 3, train_positive: 3, train_negative: 10}\n"
           "train: {epochs: 1, optimizer: adam, lr: 0.001, weight_decay: 0}\n";
  }
  ASSERT_EQ(run("train train.yaml --out run", &log), 0) << log;
  ASSERT_EQ(run("synth train.yaml --out route", &log), 0) << log;
  // The run's metrics give the thresholds a robot carries over, on this radius's scale.
  std::ifstream metrics_file(dir / "run/metrics.json");
  const std::string metrics((std::istreambuf_iterator<char>(metrics_file)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"\"threshold_at_100p\"", "\"threshold_at_max_f1\"", "\"mean_margin\"", "\"metric\": \"val_pr_auc\""}) {
    EXPECT_NE(metrics.find(key), std::string::npos) << key << " missing from metrics.json";
  }
  const std::string inputs = "match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                             "--checkpoint run/checkpoints/best.pt --top-k 100 ";
  ASSERT_EQ(run(inputs + "--out top.npy", &log), 0) << log;
  EXPECT_NE(log.find("match confidence at radius 3: the model's training run's data.radius.eval"), std::string::npos)
      << log;
  const Matrix<int64_t> idx = read_npy_int64((dir / "top.npy").string());
  const Matrix<float> dist = read_descriptor_matrix((dir / "top_distances.npy").string());
  const Matrix<float> conf = read_descriptor_matrix((dir / "top_confidence.npy").string());
  int64_t differs_from_default = 0;
  for (int64_t j = 0; j < idx.rows; ++j) {
    ASSERT_NEAR(conf(j, 0), expected_confidence(idx, dist, j, 3), 1e-6) << "query " << j;
    differs_from_default += std::abs(conf(j, 0) - expected_confidence(idx, dist, j, 10)) > 1e-6 ? 1 : 0;
  }
  EXPECT_GT(differs_from_default, 0) << "radius 3 and the default 10 give the same confidences: the case is not exercised";

  ASSERT_EQ(run("export --checkpoint run/checkpoints/best.pt --out model.pt", &log), 0) << log;
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy --model model.pt "
                "--top-k 100 --out exported.npy",
                &log),
            0)
      << log;
  EXPECT_NE(log.find("match confidence at radius 3"), std::string::npos) << log;
  const Matrix<int64_t> exported_idx = read_npy_int64((dir / "exported.npy").string());
  const Matrix<float> exported_dist = read_descriptor_matrix((dir / "exported_distances.npy").string());
  const Matrix<float> exported_conf = read_descriptor_matrix((dir / "exported_confidence.npy").string());
  for (int64_t j = 0; j < exported_idx.rows; ++j) {
    ASSERT_NEAR(exported_conf(j, 0), expected_confidence(exported_idx, exported_dist, j, 3), 1e-6) << "query " << j;
  }

  ASSERT_EQ(run(inputs + "--radius 10 --out wide.npy", &log), 0) << log;
  EXPECT_NE(log.find("--radius 10 is not the model's training run's data.radius.eval (3)"), std::string::npos) << log;
  const Matrix<float> wide = read_descriptor_matrix((dir / "wide_confidence.npy").string());
  for (int64_t j = 0; j < idx.rows; ++j) ASSERT_NEAR(wide(j, 0), expected_confidence(idx, dist, j, 10), 1e-6) << j;

  // Raw descriptors record no radius: the default, said so.
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy --top-k 5 "
                "--out raw.npy",
                &log),
            0)
      << log;
  EXPECT_NE(log.find("match confidence at radius 10: the default"), std::string::npos) << log;
}

}  // namespace cli_match_test
}  // namespace seqmatchnet
