// The command line as a user runs it: synth -> train (on the written files) -> eval -> export
// -> match, checking the run folder contents and that every path gives the same numbers.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/data/io/matrix_io.h"
#include "tests/support/cli_run.h"

namespace seqmatchnet {
namespace cli_workflow_test {

namespace fs = std::filesystem;

class CliWorkflow : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("seqmatchnet_cli_workflow_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  // Runs the binary with `args` in the test's folder; returns the exit code, output in `log`.
  int run(const std::string& args, std::string* log = nullptr) {
    const test::RunResult r = test::run_seqmatchnet_in(dir, args);
    if (log) *log = r.output;
    return r.exit_code;
  }

  nlohmann::json json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }

  fs::path dir;
};

TEST_F(CliWorkflow, SynthTrainEvalExportMatch) {
  {
    std::ofstream cfg(dir / "synth.yaml");
    cfg << "data:\n  synthetic: {seed: 3, reference_frames: 500, dim: 16}\n";
  }
  std::string log;
  ASSERT_EQ(run("synth synth.yaml --out route", &log), 0) << log;
  for (const char* f : {"reference_descriptors.npy", "reference_positions.npy", "reference_seq_bounds.npy",
                        "query_descriptors.npy", "query_positions.npy", "query_seq_bounds.npy"}) {
    EXPECT_TRUE(fs::exists(dir / "route" / f)) << f;
  }
  const int64_t n_query = read_descriptor_matrix((dir / "route/query_descriptors.npy").string()).rows;
  {
    std::ofstream cfg(dir / "files.yaml");
    cfg << "name: files\n"
           "data:\n  source: files\n"
           "  reference: {descriptors: route/reference_descriptors.npy, positions: route/reference_positions.npy,"
           " seq_bounds: route/reference_seq_bounds.npy}\n"
           "  query: {descriptors: route/query_descriptors.npy, positions: route/query_positions.npy}\n"
           "  splits:\n    train: {reference: [0, 300], query: [0, 300]}\n"
           "    val: {reference: [300, 400], query: [300, 400]}\n"
           "    test: {reference: [400, 500], query: [400, " << n_query << "]}\n"
           "  radius: {eval: 4, train_positive: 4, train_negative: 20}\n"
           "train: {epochs: 2, optimizer: adam, lr: 0.001, weight_decay: 0}\n";
  }
  ASSERT_EQ(run("train files.yaml --out run", &log), 0) << log;
  EXPECT_NE(log.find("trained, sequence matching (L=5)"), std::string::npos) << log;
  for (const char* f : {"config.yaml", "metrics.json", "log.txt", "checkpoints/best.pt", "checkpoints/last.pt"}) {
    EXPECT_TRUE(fs::exists(dir / "run" / f)) << f;
  }
  const nlohmann::json train_metrics = json(dir / "run/metrics.json");
  EXPECT_EQ(train_metrics["history"].size(), 2u);
  EXPECT_TRUE(train_metrics["val"]["recall"].contains("5"));
  EXPECT_TRUE(train_metrics["test"]["recall"].contains("1"));
  // The resolved config lists defaults too, and re-runs as is.
  std::ifstream resolved(dir / "run/config.yaml");
  const std::string resolved_text((std::istreambuf_iterator<char>(resolved)), std::istreambuf_iterator<char>());
  EXPECT_NE(resolved_text.find("negative_pool: 1000"), std::string::npos);

  ASSERT_EQ(run("eval run/config.yaml --checkpoint run/checkpoints/best.pt --split test --out ev", &log), 0) << log;
  const nlohmann::json eval_metrics = json(dir / "ev/metrics.json");
  EXPECT_EQ(eval_metrics["split"], "test");
  EXPECT_EQ(eval_metrics["seq_len"], 5);
  EXPECT_DOUBLE_EQ(eval_metrics["recall"]["1"].get<double>(), train_metrics["test"]["recall"]["1"].get<double>());
  ASSERT_EQ(run("eval run/config.yaml --split test --out raw", &log), 0) << log;
  EXPECT_DOUBLE_EQ(json(dir / "raw/metrics.json")["recall"]["1"].get<double>(),
                   train_metrics["raw_baseline"]["sequence"]["recall"]["1"].get<double>());

  // The shortlist through --set: k = 100 covers the 100 test reference frames, so it ranks them all
  // (ties of frames sharing a window at a bound may order differently from the matrix's).
  ASSERT_EQ(run("eval run/config.yaml --split test --set eval.shortlist.enabled=true --out raw_shortlist", &log), 0)
      << log;
  EXPECT_NEAR(json(dir / "raw_shortlist/metrics.json")["recall"]["1"].get<double>(),
              json(dir / "raw/metrics.json")["recall"]["1"].get<double>(), 0.02);

  ASSERT_EQ(run("export --checkpoint run/checkpoints/best.pt --out model.pt", &log), 0) << log;
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--checkpoint run/checkpoints/best.pt --precision fp32 --out m_ckpt.npy", &log), 0) << log;
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--model model.pt --precision fp32 --out m_model.h5:/distances", &log), 0) << log;
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--model model.pt --precision fp32 --top-k 3 --out top.npy", &log), 0) << log;
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--model model.pt --precision fp32 --top-k 3 --shortlist hnsw --out short.npy", &log), 0) << log;
  const Matrix<float> a = read_descriptor_matrix((dir / "m_ckpt.npy").string());
  const Matrix<float> b = read_descriptor_matrix((dir / "m_model.h5:/distances").string());
  ASSERT_EQ(a.rows, 500);
  ASSERT_EQ(a.cols, n_query);
  ASSERT_EQ(b.rows, a.rows);
  ASSERT_EQ(b.cols, a.cols);
  // In float32 the checkpoint and its export give the same matrix.
  for (size_t i = 0; i < a.values.size(); i += 97) EXPECT_NEAR(a.values[i], b.values[i], 1e-5);
  // By default (precision auto: bf16 on a CPU with bf16 instructions) within bf16's rounding of it.
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--checkpoint run/checkpoints/best.pt --out m_auto.npy", &log), 0) << log;
  const Matrix<float> by_default = read_descriptor_matrix((dir / "m_auto.npy").string());
  ASSERT_EQ(by_default.values.size(), a.values.size());
  for (size_t i = 0; i < a.values.size(); i += 97) {
    if (std::isinf(a.values[i])) {
      EXPECT_TRUE(std::isinf(by_default.values[i])) << i;
    } else {
      EXPECT_NEAR(by_default.values[i], a.values[i], 5e-3) << i;
    }
  }
  // The paper's conv2d form of Eq. 4 gives the same matrix as the default shifted sums.
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--checkpoint run/checkpoints/best.pt --precision fp32 --aggregation conv2d --out m_conv.npy", &log), 0) << log;
  const Matrix<float> conv = read_descriptor_matrix((dir / "m_conv.npy").string());
  ASSERT_EQ(conv.values.size(), a.values.size());
  for (size_t i = 0; i < a.values.size(); ++i) {
    if (std::isinf(a.values[i])) {
      EXPECT_TRUE(std::isinf(conv.values[i])) << i;
    } else {
      ASSERT_NEAR(conv.values[i], a.values[i], 1e-5) << i;
    }
  }
  EXPECT_NE(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--aggregation conv3d --out bad.npy", &log), 0);
  EXPECT_NE(log.find("--aggregation"), std::string::npos) << log;
  const Matrix<double> top_idx = read_position_matrix((dir / "top.npy").string());
  const Matrix<float> top_dist = read_descriptor_matrix((dir / "top_distances.npy").string());
  ASSERT_EQ(top_idx.rows, n_query);
  ASSERT_EQ(top_idx.cols, 3);
  for (int64_t j = 0; j < n_query; j += 37) {
    // The nearest reference of query j in the full matrix is top-1, with the same distance.
    float best = a(0, j);
    for (int64_t i = 1; i < a.rows; ++i) best = std::min(best, a(i, j));
    EXPECT_NEAR(top_dist(j, 0), best, 1e-5);
    EXPECT_NEAR(a(static_cast<int64_t>(top_idx(j, 0)), j), best, 1e-5);
  }
  // Online (one query frame at a time): the trailing window ending at query frame j is the
  // centred window of frame j - 2 at L = 5, so its best score is that column's minimum, reached
  // at the reference frame aligned with j (the centre + 2).
  ASSERT_EQ(run("match --reference route/reference_descriptors.npy --query route/query_descriptors.npy "
                "--checkpoint run/checkpoints/best.pt --precision fp32 --online --top-k 2 --out online.npy", &log), 0) << log;
  EXPECT_NE(log.find("latency median"), std::string::npos) << log;
  const Matrix<double> online_idx = read_position_matrix((dir / "online.npy").string());
  const Matrix<float> online_dist = read_descriptor_matrix((dir / "online_distances.npy").string());
  ASSERT_EQ(online_idx.rows, n_query);
  ASSERT_EQ(online_idx.cols, 2);
  for (int64_t j = 4; j < n_query; j += 29) {
    float best = a(0, j - 2);
    for (int64_t i = 1; i < a.rows; ++i) best = std::min(best, a(i, j - 2));
    EXPECT_NEAR(online_dist(j, 0), best, 1e-4) << "query " << j;
    EXPECT_NEAR(a(static_cast<int64_t>(online_idx(j, 0)) - 2, j - 2), best, 1e-4) << "query " << j;
    EXPECT_LE(online_dist(j, 0), online_dist(j, 1));
  }
  // The shortlist's lists hold exact sequence distances, ascending, never better than the best.
  const Matrix<double> short_idx = read_position_matrix((dir / "short.npy").string());
  const Matrix<float> short_dist = read_descriptor_matrix((dir / "short_distances.npy").string());
  ASSERT_EQ(short_idx.rows, n_query);
  ASSERT_EQ(short_idx.cols, 3);
  for (int64_t j = 0; j < n_query; j += 37) {
    for (int64_t c = 0; c < 3; ++c) {
      EXPECT_NEAR(a(static_cast<int64_t>(short_idx(j, c)), j), short_dist(j, c), 1e-5) << j << "," << c;
      EXPECT_GE(short_dist(j, c) + 1e-5, top_dist(j, c)) << j << "," << c;
    }
  }
}

TEST_F(CliWorkflow, HelpOnEveryCommand) {
  for (const char* cmd : {"", "train ", "eval ", "match ", "export ", "synth ", "info "}) {
    std::string log;
    EXPECT_EQ(run(std::string(cmd) + "--help", &log), 0) << cmd;
    EXPECT_NE(log.find("Usage"), std::string::npos) << cmd << log;
  }
}

}  // namespace cli_workflow_test
}  // namespace seqmatchnet
