// Scheduler preemption with the real binary: SIGTERM during training finishes the step, saves
// last.pt with the position inside the epoch, exits 143 with one line saying how to resume, and
// `--resume` ends with the weights of an uninterrupted run.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_preemption_test {

namespace fs = std::filesystem;

class CliPreemption : public test::TempFolderTest {
 protected:
  CliPreemption() : TempFolderTest("seqmatchnet_preemption_") {}

  // A training long enough to be stopped while it runs: ~1 s an epoch on two idle cores.
  std::string config() const {
    return write_file("train.yaml",
                      "name: preempt\n"
                      "data:\n  synthetic: {seed: 5, reference_frames: 3000, dim: 32}\n"
                      "  splits:\n    train: {reference: [0, 2500], query: [0, 2500]}\n"
                      "    test: {reference: [2500, 3000], query: [2500, 2990]}\n"
                      "  radius: {eval: 4, train_positive: 4, train_negative: 20}\n"
                      "train: {epochs: 6, batch_size: 8, cache_refresh: 500, negative_pool: 200}\n");
  }

  // Runs the binary with `args` in the test's folder; returns the exit code, output in `log`.
  int run(const std::string& args, std::string* log) const {
    const test::RunResult r = test::run_seqmatchnet_in(dir(), args);
    if (log) *log = r.output;
    return r.exit_code;
  }
};

TEST_F(CliPreemption, SigtermSavesThePositionAndResumeEqualsAnUninterruptedRun) {
  const std::string cfg = config();
  const std::string log_file = path("preempted.txt");
  const pid_t child = test::start_seqmatchnet_in(dir(), log_file, {"train", cfg, "--out", "stopped"});
  ASSERT_GE(child, 0);
  // Wait (at most 60 s) until training has started, then a moment more so a few steps ran.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (test::read_file(log_file).find("training on") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const std::optional<int> stopped_status = test::stop_and_wait(child, SIGTERM, 60);
  ASSERT_TRUE(stopped_status.has_value()) << "the process did not stop within 60 s of SIGTERM";
  const int status = *stopped_status;
  const std::string log = test::read_file(log_file);
  ASSERT_TRUE(WIFEXITED(status)) << log;
  ASSERT_EQ(WEXITSTATUS(status), 143) << log;
  EXPECT_TRUE(test::contains(log, "--resume stopped")) << log;
  EXPECT_FALSE(fs::exists(dir() / "stopped/metrics.json"));  // not finished: nothing evaluated
  const LoadedCheckpoint stopped = load_checkpoint((dir() / "stopped/checkpoints/last.pt").string());
  EXPECT_LT(stopped.state.epoch, 6);
  // Almost always inside an epoch; a signal that lands while an epoch's checkpoint is written
  // stops at that epoch's end instead.
  const bool at_boundary = test::contains(log, "stopped at the end of epoch");
  EXPECT_TRUE(stopped.state.mid_epoch() || at_boundary) << log;

  std::string resumed_log, full_log;
  ASSERT_EQ(run("train '" + cfg + "' --resume stopped", &resumed_log), 0) << resumed_log;
  if (!at_boundary) {
    EXPECT_TRUE(test::contains(resumed_log, "inside epoch " + std::to_string(stopped.state.epoch + 1))) << resumed_log;
  }
  ASSERT_EQ(run("train '" + cfg + "' --out full", &full_log), 0) << full_log;
  LoadedCheckpoint a = load_checkpoint((dir() / "full/checkpoints/last.pt").string());
  LoadedCheckpoint b = load_checkpoint((dir() / "stopped/checkpoints/last.pt").string());
  EXPECT_EQ(b.state.epoch, 6);
  EXPECT_TRUE(torch::allclose(a.transform()->linear()->weight, b.transform()->linear()->weight, 1e-6, 1e-7));
  EXPECT_TRUE(torch::allclose(a.transform()->linear()->bias, b.transform()->linear()->bias, 1e-6, 1e-7));
}

}  // namespace cli_preemption_test
}  // namespace seqmatchnet
