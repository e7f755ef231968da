// RunFolder: what each use may do with a folder that already holds outputs, the lock it holds,
// and the log file.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include <spdlog/spdlog.h>

#include "seqmatchnet/common/folder_lock.h"
#include "seqmatchnet/common/run_folder.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;
using test::read_file;

class RunFolderTest : public test::TempFolderTest {
 protected:
  RunFolderTest() : TempFolderTest("seqmatchnet_run_folder_") {}

  // A folder as a finished train run leaves it, plus a file of the user's.
  std::string finished_train_run() const {
    const fs::path run = dir() / "run";
    fs::create_directories(run / "checkpoints");
    for (const char* name : {"config.yaml", "metrics.json", "log.txt", "checkpoints/last.pt", "notes.txt"}) {
      write_file((fs::path("run") / name).string(), std::string("old ") + name);
    }
    return run.string();
  }

  // Every path under `folder`, relative, with its contents: to see that nothing changed.
  static std::set<std::string> snapshot(const std::string& folder) {
    std::set<std::string> entries;
    for (const auto& e : fs::recursive_directory_iterator(folder)) {
      const std::string relative = fs::relative(e.path(), folder).string();
      entries.insert(e.is_regular_file() ? relative + "=" + read_file(e.path().string()) : relative + "/");
    }
    return entries;
  }
};

TEST_F(RunFolderTest, NewRunRefusesAFolderHoldingARunAndChangesNothing) {
  const std::string run = finished_train_run();
  const std::set<std::string> before = snapshot(run);
  const std::string message = error_of([&] { RunFolder::check(run, RunFolderUse::kNewRun); });
  EXPECT_TRUE(contains(message, run + ": holds a run already (checkpoints/, metrics.json, config.yaml, log.txt)"));
  EXPECT_TRUE(contains(message, "--resume " + run));
  EXPECT_TRUE(contains(message, "--overwrite"));
  EXPECT_EQ(error_of([&] { RunFolder folder(run, RunFolderUse::kNewRun); }), message);
  EXPECT_EQ(snapshot(run), before);  // not even a lock file or a log line
}

TEST_F(RunFolderTest, NewRunAcceptsAFolderWithoutRunOutputs) {
  write_file("notes.txt", "mine");
  RunFolder folder(dir().string(), RunFolderUse::kNewRun);
  EXPECT_TRUE(fs::exists(dir() / "log.txt"));
  EXPECT_EQ(read_file(path("notes.txt")), "mine");
}

TEST_F(RunFolderTest, ResumeKeepsEverything) {
  const std::string run = finished_train_run();
  { RunFolder folder(run, RunFolderUse::kResume); }
  EXPECT_EQ(read_file(run + "/checkpoints/last.pt"), "old checkpoints/last.pt");
  EXPECT_EQ(read_file(run + "/metrics.json"), "old metrics.json");
}

TEST_F(RunFolderTest, OverwriteRemovesTheRunsOutputsAndTheirTemporariesOnly) {
  const std::string run = finished_train_run();
  write_file("run/metrics.json.tmp.123.0", "half written");
  write_file("run/eval.yaml", "kept");
  {
    RunFolder folder(run, RunFolderUse::kOverwrite);
    spdlog::info("the new run");
  }
  EXPECT_FALSE(fs::exists(run + "/checkpoints"));
  EXPECT_FALSE(fs::exists(run + "/metrics.json"));
  EXPECT_FALSE(fs::exists(run + "/config.yaml"));
  EXPECT_FALSE(fs::exists(run + "/metrics.json.tmp.123.0"));
  EXPECT_EQ(read_file(run + "/notes.txt"), "old notes.txt");
  EXPECT_EQ(read_file(run + "/eval.yaml"), "kept");
  const std::string log = read_file(run + "/log.txt");
  EXPECT_FALSE(contains(log, "old log.txt"));
  EXPECT_TRUE(contains(log, "the new run"));
}

TEST_F(RunFolderTest, ResultsReplaceTheirOwnButRefuseATrainRun) {
  const std::string run = finished_train_run();
  EXPECT_TRUE(contains(error_of([&] { RunFolder::check(run, RunFolderUse::kResults); }),
                       run + ": holds a train run (checkpoints/)"));
  fs::create_directories(dir() / "eval");
  write_file("eval/metrics.json", "earlier results");
  RunFolder::check(path("eval"), RunFolderUse::kResults);
  RunFolder folder(path("eval"), RunFolderUse::kResults);
  EXPECT_EQ(read_file(path("eval/metrics.json")), "earlier results");  // replaced only when the command writes
}

TEST_F(RunFolderTest, HoldsTheFolderLockWhileOpen) {
  std::optional<RunFolder> first(std::in_place, path("run"), RunFolderUse::kNewRun);
  const std::string pid = "in use by pid " + std::to_string(::getpid());
  EXPECT_TRUE(contains(error_of([&] { RunFolder::check(path("run"), RunFolderUse::kResume); }), pid));
  EXPECT_TRUE(contains(error_of([&] { RunFolder second(path("run"), RunFolderUse::kOverwrite); }), pid));
  first.reset();
  RunFolder second(path("run"), RunFolderUse::kResume);
}

TEST_F(RunFolderTest, LogLinesReachTheFileAsTheyAreLogged) {
  RunFolder folder(path("run"), RunFolderUse::kNewRun);
  spdlog::info("first line");
  // No flush: a run killed now keeps the line.
  EXPECT_TRUE(contains(read_file(folder.file("log.txt")), "[info] first line\n"));
}

}  // namespace
}  // namespace seqmatchnet
