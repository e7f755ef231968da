// Run folders through the real binary (SEQMATCHNET_BINARY): train refuses a folder holding a run
// unless --resume or --overwrite, eval never replaces a train run's files, one process at a time
// per folder, and a full disk ends the command with one line (exit 2) that keeps the last good
// checkpoint.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/common/folder_lock.h"
#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"
#include "tests/support/tmpfs_mount.h"

namespace seqmatchnet {
namespace cli_run_folder_test {

namespace fs = std::filesystem;
using test::contains;
using test::read_file;
using test::expect_user_error;
using test::RunResult;

class CliRunFolderTest : public test::TempFolderTest {
 protected:
  CliRunFolderTest() : TempFolderTest("seqmatchnet_cli_run_folder_") {}
  void SetUp() override {
    TempFolderTest::SetUp();
    write_file("tiny.yaml",
               "name: runfoldertest\n"
               "data:\n"
               "  source: synthetic\n"
               "  synthetic:\n"
               "    reference_frames: 200\n"
               "    dim: 16\n"
               "eval:\n"
               "  seq_len: 3\n"
               "  recall_at: [1, 5]\n"
               "train:\n"
               "  epochs: 1\n");
  }
  void TearDown() override {
    disk_.reset();  // unmounts before the folder is removed
    TempFolderTest::TearDown();
  }

  // Runs `seqmatchnet ARGS` in the test's folder.
  RunResult run(const std::string& args) const { return test::run_seqmatchnet_in(dir(), args); }

  // Every path under `folder` with its size and modification time: to see that nothing changed.
  static std::set<std::string> snapshot(const fs::path& folder) {
    std::set<std::string> entries;
    for (const auto& e : fs::recursive_directory_iterator(folder)) {
      std::string entry = fs::relative(e.path(), folder).string();
      if (e.is_regular_file()) {
        entry += " " + std::to_string(e.file_size()) + " " +
                 std::to_string(fs::last_write_time(e.path()).time_since_epoch().count()) + " " +
                 std::to_string(std::hash<std::string>()(read_file(e.path().string())));
      }
      entries.insert(entry);
    }
    return entries;
  }

  // Names of temporaries (".tmp.") anywhere under `folder`.
  static std::vector<std::string> temporaries_under(const fs::path& folder) {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(folder)) {
      if (contains(e.path().filename().string(), ".tmp.")) found.push_back(e.path().string());
    }
    return found;
  }

  static size_t count_of(const std::string& text, const std::string& part) {
    size_t n = 0;
    for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
    return n;
  }

  // A small tmpfs at dir()/disk; false (and the test should skip) when mounting is refused.
  bool mount_disk(size_t bytes) {
    disk_ = std::make_unique<test::TmpfsMount>(dir() / "disk", bytes);
    return disk_->mounted();
  }

  std::unique_ptr<test::TmpfsMount> disk_;
};

TEST_F(CliRunFolderTest, TrainRefusesAFolderHoldingARunAndTouchesNothing) {
  const RunResult first = run("train tiny.yaml --out run");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::set<std::string> before = snapshot(dir() / "run");
  const RunResult second = run("train tiny.yaml --out run");
  expect_user_error(second, {"run: holds a run already (checkpoints/, metrics.json, config.yaml, log.txt)",
                             "--resume run", "--overwrite"});
  EXPECT_EQ(snapshot(dir() / "run"), before);  // log.txt included
  // The default folder (runs/<name>/train) is protected the same way.
  ASSERT_EQ(run("train tiny.yaml").exit_code, 0);
  expect_user_error(run("train tiny.yaml"), {"runs/runfoldertest/train: holds a run already"});
}

TEST_F(CliRunFolderTest, OverwriteReplacesTheRunAndKeepsOtherFiles) {
  ASSERT_EQ(run("train tiny.yaml --out run").exit_code, 0);
  write_file("run/notes.txt", "mine");
  const RunResult r = run("train tiny.yaml --out run --overwrite --set train.epochs=2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "run: removed the previous run (checkpoints/, metrics.json, config.yaml, log.txt)"));
  EXPECT_EQ(nlohmann::json::parse(read_file(path("run/metrics.json")))["history"].size(), 2u);
  EXPECT_TRUE(contains(read_file(path("run/config.yaml")), "epochs: 2"));
  EXPECT_EQ(count_of(read_file(path("run/log.txt")), "output folder run"), 1u) << "the old run's log is gone";
  EXPECT_EQ(read_file(path("run/notes.txt")), "mine");
  expect_user_error(run("train tiny.yaml --resume run --overwrite"), {"--overwrite", "--resume"});
}

TEST_F(CliRunFolderTest, EvalAndFiguresNeverReplaceATrainRunsFiles) {
  ASSERT_EQ(run("train tiny.yaml --out run").exit_code, 0);
  const std::set<std::string> before = snapshot(dir() / "run");
  expect_user_error(run("eval tiny.yaml --checkpoint run/checkpoints/best.pt --out run"),
                    {"run: holds a train run (checkpoints/)", "another --out"});
  expect_user_error(run("figures tiny.yaml --out run"), {"run: holds a train run (checkpoints/)"});
  EXPECT_EQ(snapshot(dir() / "run"), before);
  // Their own earlier results they replace: evaluating again refreshes them.
  ASSERT_EQ(run("eval tiny.yaml --out ev").exit_code, 0);
  const RunResult again = run("eval tiny.yaml --checkpoint run/checkpoints/best.pt --out ev");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(contains(read_file(path("ev/metrics.json")), "best.pt"));
}

TEST_F(CliRunFolderTest, SecondProcessOnAFolderIsRefusedNamingTheHolder) {
  fs::create_directories(dir() / "run");
  std::unique_ptr<FolderLock> held = std::make_unique<FolderLock>(path("run"));  // this test is the holder
  const std::set<std::string> before = snapshot(dir() / "run");
  const std::string holder = "run: in use by pid " + std::to_string(::getpid());
  for (const char* args : {"train tiny.yaml --out run", "train tiny.yaml --out run --overwrite",
                           "eval tiny.yaml --out run"}) {
    expect_user_error(run(args), {holder, " since ", "wait for it to end"});
  }
  EXPECT_EQ(snapshot(dir() / "run"), before);
  held.reset();
  const RunResult free = run("train tiny.yaml --out run");
  EXPECT_EQ(free.exit_code, 0) << free.output;
}

TEST_F(CliRunFolderTest, RunningTrainHoldsItsFolderUntilKilled) {
  // A real second process: a long training in the background, bounded by timeout(1) should the
  // test die before it kills it.
  const std::string command = "cd '" + dir().string() + "' && timeout -s KILL 300 '" + SEQMATCHNET_BINARY +
                              "' train tiny.yaml --out run --set train.epochs=1000 > background.txt 2>&1 &";
  ASSERT_EQ(std::system(command.c_str()), 0);
  // The engine's pid, from the lock file, once training is under way.
  std::string pid;
  for (int i = 0; i < 600 && pid.empty(); ++i) {
    const std::string record = read_file(path("run/.lock"));
    if (record.rfind("pid ", 0) == 0 && fs::exists(path("run/config.yaml"))) pid = record.substr(4, record.find('\n') - 4);
    if (pid.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(pid.empty()) << read_file(path("background.txt"));
  expect_user_error(run("train tiny.yaml --resume run"), {"run: in use by pid " + pid, "(seqmatchnet train tiny.yaml"});
  ASSERT_EQ(::kill(std::stoi(pid), SIGKILL), 0);
  // kill -9 leaves no stale lock: the kernel dropped it with the process.
  RunResult after;
  for (int i = 0; i < 100; ++i) {
    after = run("train tiny.yaml --out run --overwrite");
    if (!contains(after.output, "in use by")) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the process may take a moment to go
  }
  EXPECT_EQ(after.exit_code, 0) << after.output;
}

TEST_F(CliRunFolderTest, FullDiskDuringTrainingKeepsTheLastGoodCheckpoint) {
  if (!mount_disk(8 << 20)) GTEST_SKIP() << disk_->refusal();
  // D = 256: a checkpoint of ~0.5 MiB, far more than the 128 KiB left below.
  const std::string set_dim = " --set data.synthetic.dim=256";
  const RunResult first = run("train tiny.yaml --out disk/run" + set_dim);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string last = path("disk/run/checkpoints/last.pt");
  const std::string good = read_file(last);
  disk_->fill_leaving(128 * 1024);
  const RunResult r = run("train tiny.yaml --resume disk/run --set train.epochs=2" + set_dim);
  expect_user_error(r, {"disk/run/checkpoints/", ".pt: cannot write: No space left on device"});
  EXPECT_EQ(temporaries_under(disk_->path()), std::vector<std::string>{});
  EXPECT_EQ(read_file(last), good);
  EXPECT_EQ(load_checkpoint(last).state.epoch, 1);
  // With space again, the run resumes from that checkpoint.
  fs::remove(disk_->path() / "filler");
  const RunResult resumed = run("train tiny.yaml --resume disk/run --set train.epochs=2" + set_dim);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_TRUE(contains(resumed.output, "resuming disk/run after epoch 1"));
}

TEST_F(CliRunFolderTest, FullDiskWhileExporting) {
  if (!mount_disk(4 << 20)) GTEST_SKIP() << disk_->refusal();
  ASSERT_EQ(run("train tiny.yaml --out run --set data.synthetic.dim=256").exit_code, 0);
  disk_->fill_leaving(64 * 1024);
  expect_user_error(run("export --checkpoint run/checkpoints/best.pt --out disk/model.pt"),
                    {"disk/model.pt: cannot write: No space left on device"});
  EXPECT_EQ(temporaries_under(disk_->path()), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(path("disk/model.pt")));
}

}  // namespace cli_run_folder_test
}  // namespace seqmatchnet
