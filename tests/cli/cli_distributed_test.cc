// Data-parallel training with the real binary: `train --nproc 2` (two worker processes meeting
// through c10d on this machine) gives the weights and metrics of one process, epoch by epoch
// (validation and the final evaluations shared by both); `eval --nproc 2` the metrics of one; a
// run resumes with another worker count; a killed worker ends the job within seconds with a
// line naming it, and --resume then continues; a worker that cannot reach its rendezvous says
// so in one line.

#include <gtest/gtest.h>

#include <cmath>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_distributed_test {

namespace fs = std::filesystem;

class CliDistributed : public test::TempFolderTest {
 protected:
  CliDistributed() : TempFolderTest("seqmatchnet_distributed_") {}

  // Small enough for seconds an epoch; uneven shares everywhere: 3 chunks of 250 queries, 7
  // triplets a step.
  std::string config(int epochs, int reference_frames = 1500) const {
    const int train_end = reference_frames * 4 / 5, val_end = reference_frames * 9 / 10;
    std::ostringstream s;
    s << "name: dp\n"
      << "threads: 1\n"
      << "data:\n  synthetic: {seed: 9, reference_frames: " << reference_frames << ", dim: 32}\n"
      << "  splits:\n    train: {reference: [0, " << train_end << "], query: [0, " << train_end << "]}\n"
      << "    val: {reference: [" << train_end << ", " << val_end << "], query: [" << train_end << ", " << val_end << "]}\n"
      << "    test: {reference: [" << val_end << ", " << reference_frames << "], query: [" << val_end << ", "
      << reference_frames - 10 << "]}\n"
      << "  radius: {eval: 4, train_positive: 4, train_negative: 20}\n"
      << "train: {epochs: " << epochs << ", batch_size: 7, cache_refresh: 250, negative_pool: 100, precision: fp32}\n"
      // float32: workers and one process agree to its rounding (in bf16, to bf16's: docs/distributed.md).
      << "eval: {precision: fp32}\n";
    return write_file("train" + std::to_string(epochs) + "_" + std::to_string(reference_frames) + ".yaml", s.str());
  }

  // Runs the binary with `args` in the test folder; returns the exit status, output in `log`.
  int run(const std::string& args, std::string* log, const std::string& env = "") const {
    const std::string out = path("run_output.txt");
    const std::string cmd = "cd '" + dir().string() + "' && " + env + " '" SEQMATCHNET_BINARY "' " + args + " > '" + out + "' 2>&1";
    const int status = std::system(cmd.c_str());
    *log = test::read_file(out);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  LoadedCheckpoint last(const std::string& run) const {
    return load_checkpoint((dir() / run / "checkpoints/last.pt").string());
  }

  // Over every parameter of the two models (same kind and shapes).
  static double max_abs_difference(LoadedCheckpoint a, LoadedCheckpoint b) {
    const std::vector<torch::Tensor> pa = a.model->parameters(), pb = b.model->parameters();
    EXPECT_EQ(pa.size(), pb.size());
    double most = 0;
    for (size_t i = 0; i < std::min(pa.size(), pb.size()); ++i) {
      most = std::max(most, (pa[i] - pb[i]).abs().max().item<double>());
    }
    return most;
  }

  // Starts `train CONFIG --out OUT --nproc 2` in the test folder, output to `log_file`; the
  // launcher's pid.
  pid_t start_two_workers(const std::string& cfg, const std::string& out, const std::string& log_file) const {
    const pid_t launcher = fork();
    if (launcher == 0) {
      if (chdir(dir().c_str()) != 0) _exit(127);
      const int fd = ::open(log_file.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execl(SEQMATCHNET_BINARY, SEQMATCHNET_BINARY, "train", cfg.c_str(), "--out", out.c_str(), "--nproc", "2",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    return launcher;
  }

  // Waits (at most 120 s) until `log_file` holds `line`.
  static void wait_for_line(const std::string& log_file, const std::string& line) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (test::read_file(log_file).find(line) == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  // Waits at most `limit` for `pid` to exit; its status, or -1 (then killed) when it did not.
  static int wait_exit(pid_t pid, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid, &status, WNOHANG) == pid) return status;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -1;
  }

  nlohmann::json metrics(const std::string& run) const {
    return nlohmann::json::parse(test::read_file((dir() / run / "metrics.json").string()));
  }
};

// The confidences (precision-recall thresholds, ascending) of `a` without a partner in `b`
// within 1e-6: the queries whose match confidence the two runs disagree on.
size_t unmatched_thresholds(const std::vector<double>& a, const std::vector<double>& b) {
  size_t i = 0, j = 0, unmatched = 0;
  while (i < a.size() && j < b.size()) {
    if (std::abs(a[i] - b[j]) <= 1e-6) ++i, ++j;
    else if (a[i] < b[j]) ++i, ++unmatched;
    else ++j;
  }
  return unmatched + (a.size() - i);
}

// The train metrics `a` (one process) and `b` (two workers): raw baselines to the bit; the
// trained model's val and test reports too but for what is read off match confidences (the
// curve's thresholds, the thresholds of recall_at_100p and max_f1, the mean margin), within 1e-6.
// The workers sum the gradient in another order than one process does, so the weights agree to
// rounding, not to the bit; with `flips` > 0, up to that many queries may then land on the other
// side of a tie (a recall differs by at most flips / queries, as many confidences lack a partner).
void expect_same_reports(const nlohmann::json& a, const nlohmann::json& b, int flips = 0) {
  EXPECT_EQ(a["raw_baseline"], b["raw_baseline"]);
  for (const char* split : {"val", "test"}) {
    nlohmann::json ra = a[split], rb = b[split];
    const std::vector<double> ta = ra["precision_recall"]["curve"]["threshold"],
                              tb = rb["precision_recall"]["curve"]["threshold"];
    ASSERT_EQ(ta.size(), tb.size()) << split;
    EXPECT_LE(unmatched_thresholds(ta, tb), static_cast<size_t>(flips)) << split;
    ra["precision_recall"]["curve"].erase("threshold");
    rb["precision_recall"]["curve"].erase("threshold");
    for (const char* key : {"threshold_at_100p", "threshold_at_max_f1", "mean_margin"}) {
      const nlohmann::json& va = ra["precision_recall"][key];
      const nlohmann::json& vb = rb["precision_recall"][key];
      ASSERT_EQ(va.is_null(), vb.is_null()) << split << " " << key;
      if (!va.is_null()) EXPECT_NEAR(va.get<double>(), vb.get<double>(), 1e-6) << split << " " << key;
      ra["precision_recall"].erase(key);
      rb["precision_recall"].erase(key);
    }
    if (flips == 0) {
      EXPECT_EQ(ra, rb) << split;
      continue;
    }
    const double step = flips / ra["num_queries"].get<double>() + 1e-12;
    for (auto it = ra["recall"].begin(); it != ra["recall"].end(); ++it)
      EXPECT_NEAR(it.value().get<double>(), rb["recall"][it.key()].get<double>(), step) << split << " R@" << it.key();
    EXPECT_NEAR(ra["precision_recall"]["auc"].get<double>(), rb["precision_recall"]["auc"].get<double>(), 2 * step) << split;
  }
}

TEST_F(CliDistributed, TwoWorkersTrainAsOneProcessEpochByEpochAndResumeWithAnotherCount) {
  std::string log;
  // Epoch 1 with one process and with two workers.
  ASSERT_EQ(run("train '" + config(1) + "' --out one", &log), 0) << log;
  ASSERT_EQ(run("train '" + config(1) + "' --out two --nproc 2", &log), 0) << log;
  EXPECT_LT(max_abs_difference(last("one"), last("two")), 1e-5);
  EXPECT_EQ(last("two").state.epoch, 1);
  // provenance.json says how the run was spread.
  const nlohmann::json job_two = nlohmann::json::parse(test::read_file((dir() / "two" / "provenance.json").string()))["job"];
  EXPECT_EQ(job_two.value("workers", 0), 2) << job_two;
  EXPECT_EQ(nlohmann::json::parse(test::read_file((dir() / "one" / "provenance.json").string()))["job"].value("workers", 0), 1);
  for (const auto& [from, to] : {std::pair<const char*, const char*>{"two", "two_then_one"}, {"one", "one_then_two"}}) {
    fs::copy(dir() / from, dir() / to, fs::copy_options::recursive);
    fs::remove(dir() / to / ".lock");
  }
  // Epochs 2 and 3: each continues with its own count, and each also with the other count.
  ASSERT_EQ(run("train '" + config(3) + "' --resume one", &log), 0) << log;
  ASSERT_EQ(run("train '" + config(3) + "' --resume two --nproc 2", &log), 0) << log;
  ASSERT_EQ(run("train '" + config(3) + "' --resume two_then_one", &log), 0) << log;
  ASSERT_EQ(run("train '" + config(3) + "' --resume one_then_two --nproc 2", &log), 0) << log;
  EXPECT_EQ(last("two").state.epoch, 3);
  EXPECT_LT(max_abs_difference(last("one"), last("two")), 1e-5);
  EXPECT_LT(max_abs_difference(last("one"), last("two_then_one")), 1e-5);
  EXPECT_LT(max_abs_difference(last("one"), last("one_then_two")), 1e-5);

  // The same metrics: every epoch's triplets, skipped queries and val recall, the test recall.
  const nlohmann::json a = metrics("one"), b = metrics("two");
  ASSERT_EQ(a["history"].size(), 3u);
  ASSERT_EQ(b["history"].size(), 3u);
  for (size_t e = 0; e < 3; ++e) {
    EXPECT_EQ(a["history"][e]["triplets"], b["history"][e]["triplets"]) << e;
    EXPECT_EQ(a["history"][e]["skipped"], b["history"][e]["skipped"]) << e;
    EXPECT_EQ(a["history"][e]["val"], b["history"][e]["val"]) << e;
    EXPECT_NEAR(a["history"][e]["loss"].get<double>(), b["history"][e]["loss"].get<double>(), 1e-6) << e;
  }
  // Validation and the final evaluations ran in shares on both workers. The raw baselines (no
  // weights) are the same to the bit; the trained model's reports too, recall, PR-AUC, max F1 and
  // the curve's precision and recall, but for the curve's thresholds (match confidences): the
  // weights differ in the float summation order of the gradients, well within 1e-6.
  expect_same_reports(a, b);
  nlohmann::json best_a = a["best"], best_b = b["best"];
  EXPECT_NEAR(best_a["mean_margin"].get<double>(), best_b["mean_margin"].get<double>(), 1e-6);
  best_a.erase("mean_margin");
  best_b.erase("mean_margin");
  EXPECT_EQ(best_a, best_b);
  // Rank 0 alone logs into the run folder: one "training on" line per command, two commands.
  const std::string run_log = test::read_file((dir() / "two/log.txt").string());
  size_t starts = 0;
  for (size_t at = run_log.find("training on"); at != std::string::npos; at = run_log.find("training on", at + 1)) ++starts;
  EXPECT_EQ(starts, 2u) << run_log;
}

// metrics.json without what differs between runs: the provenance (command line, times, job)
// and the retrieval's wall time.
nlohmann::json results_of(nlohmann::json m) {
  m.erase("provenance");
  if (m.contains("retrieval")) m["retrieval"].erase("seconds");
  return m;
}

// The line of `log` that holds `text`, "" when none does.
std::string line_with(const std::string& log, const std::string& text) {
  const size_t at = log.find(text);
  if (at == std::string::npos) return "";
  const size_t begin = log.rfind('\n', at) == std::string::npos ? 0 : log.rfind('\n', at) + 1;
  return log.substr(begin, log.find('\n', at) - begin);
}

TEST_F(CliDistributed, ASeqNetTrainedByTwoWorkersValidatesAndEvaluatesAsOneProcess) {
  // Its validation and final evaluations share the descriptor retrieval among the workers.
  std::string log;
  const std::string seqnet = "--set model.kind=seqnet --set model.kernel_size=3";
  ASSERT_EQ(run("train '" + config(1) + "' " + seqnet + " --out s_one", &log), 0) << log;
  ASSERT_EQ(run("train '" + config(1) + "' " + seqnet + " --out s_two --nproc 2", &log), 0) << log;
  const nlohmann::json a = metrics("s_one"), b = metrics("s_two");
  EXPECT_EQ(a["test"]["retrieval"]["model_kind"], "seqnet");
  // A SeqNet's convolution turns the rounding of the workers' gradient sum into different val
  // scores for a query or two on some CPUs (seen on an AVX-512 EPYC: 1 query of 144): the
  // reports agree to that.
  for (auto it = a["history"][0]["val"].begin(); it != a["history"][0]["val"].end(); ++it)
    EXPECT_NEAR(it.value().get<double>(), b["history"][0]["val"][it.key()].get<double>(), 2.0 / 144 + 1e-12) << it.key();
  expect_same_reports(a, b, 2);
}

TEST_F(CliDistributed, EvalWithTwoWorkersWritesTheMetricsOfOneProcess) {
  // The train split as the evaluated one: 1200 queries, several column blocks per share.
  const std::string cfg = config(1);
  const struct {
    const char* name;
    const char* set;
  } modes[] = {
      {"exhaustive", ""},
      {"shortlist", "--set eval.shortlist.enabled=true"},
      {"velocities", "--set eval.velocities=[1,1.5] --set eval.shortlist.enabled=true --set eval.shortlist.index=ivf"},
      {"hierarchical", "--set eval.hierarchical.shortlist=smoothing"},
  };
  for (const auto& mode : modes) {
    const std::string one = std::string(mode.name) + "_one", two = std::string(mode.name) + "_two";
    std::string log_one, log_two;
    ASSERT_EQ(run("eval '" + cfg + "' --split train " + mode.set + " --out " + one, &log_one), 0) << log_one;
    ASSERT_EQ(run("eval '" + cfg + "' --split train " + mode.set + " --out " + two + " --nproc 2", &log_two), 0)
        << log_two;
    // Every value, exactly: recall, precision-recall (its curve too), the retriever's parameters.
    const nlohmann::json a = metrics(one), b = metrics(two);
    EXPECT_EQ(results_of(a), results_of(b)) << mode.name;
    EXPECT_GT(a["recall"]["1"].get<double>(), 0.1) << mode.name;
    EXPECT_EQ(b["provenance"]["job"]["workers"], 2);
    // Rank 0 alone speaks: the same result line, once; one "output folder" line.
    const std::string result = line_with(log_one, " split, L=5, ");
    ASSERT_FALSE(result.empty()) << log_one;
    EXPECT_EQ(line_with(log_two, " split, L=5, "), result) << log_two;
    EXPECT_EQ(log_two.find(" split, L=5, "), log_two.rfind(" split, L=5, ")) << log_two;
    EXPECT_EQ(log_two.find("output folder"), log_two.rfind("output folder")) << log_two;
  }
}

TEST_F(CliDistributed, EvalNprocInsideAWorkerIsRefused) {
  std::string log;
  EXPECT_EQ(run("eval '" + config(1) + "' --nproc 2", &log, "RANK=0 WORLD_SIZE=2"), 2) << log;
  EXPECT_TRUE(test::contains(log, "--nproc: RANK and WORLD_SIZE are set")) << log;
}

// The pid of the worker of launcher `launcher` whose environment says RANK=<rank>; 0 if none yet.
pid_t worker_pid(pid_t launcher, int rank) {
  std::ifstream children("/proc/" + std::to_string(launcher) + "/task/" + std::to_string(launcher) + "/children");
  pid_t pid = 0;
  while (children >> pid) {
    std::istringstream environ(test::read_file("/proc/" + std::to_string(pid) + "/environ"));
    for (std::string entry; std::getline(environ, entry, '\0');) {
      if (entry == "RANK=" + std::to_string(rank)) return pid;
    }
  }
  return 0;
}

TEST_F(CliDistributed, AKilledWorkerEndsTheJobWithALineNamingItAndResumeContinues) {
  const std::string cfg = config(40, 3000);
  const std::string log_file = path("killed.txt");
  const pid_t launcher = start_two_workers(cfg, "killed", log_file);
  ASSERT_GT(launcher, 0);
  // Once epoch 1 is checkpointed (rank 0 logs it), kill -9 rank 1.
  wait_for_line(log_file, "epoch 1: loss");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const pid_t victim = worker_pid(launcher, 1);
  ASSERT_GT(victim, 0) << test::read_file(log_file);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  const int status = wait_exit(launcher, std::chrono::seconds(60));
  ASSERT_NE(status, -1) << "the job did not end within 60 s of a worker's kill -9\n" << test::read_file(log_file);
  const std::string log = test::read_file(log_file);
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_NE(WEXITSTATUS(status), 0) << log;
  EXPECT_TRUE(test::contains(log, "seqmatchnet: error: worker rank 1 (pid " + std::to_string(victim) +
                                      ") was killed by signal 9")) << log;
  EXPECT_TRUE(test::contains(log, "seqmatchnet: error: rank 0: lost rank 1 (pid " + std::to_string(victim))) << log;

  // --resume continues from the last epoch boundary (here, with one process, a few more epochs).
  const LoadedCheckpoint stopped = last("killed");
  EXPECT_GE(stopped.state.epoch, 1);
  std::string resumed;
  ASSERT_EQ(run("train '" + cfg + "' --resume killed --set train.epochs=" + std::to_string(stopped.state.epoch + 1),
                &resumed), 0) << resumed;
  EXPECT_EQ(last("killed").state.epoch, stopped.state.epoch + 1);
}

TEST_F(CliDistributed, SigtermStopsBothWorkersAtOneStepAndAnyCountResumesToTheSameWeights) {
  const std::string cfg = config(4, 3000);
  const std::string log_file = path("stopped.txt");
  const pid_t launcher = start_two_workers(cfg, "stopped", log_file);
  ASSERT_GT(launcher, 0);
  wait_for_line(log_file, "training on");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(kill(launcher, SIGTERM), 0);  // the launcher forwards it to both workers
  const int status = wait_exit(launcher, std::chrono::seconds(60));
  const std::string log = test::read_file(log_file);
  ASSERT_NE(status, -1) << "no exit within 60 s of SIGTERM\n" << log;
  ASSERT_TRUE(WIFEXITED(status)) << log;
  ASSERT_EQ(WEXITSTATUS(status), 143) << log;
  EXPECT_FALSE(fs::exists(dir() / "stopped/metrics.json")) << log;
  const LoadedCheckpoint stopped = last("stopped");
  EXPECT_LT(stopped.state.epoch, 4) << log;

  // One process continues the two workers' run; another run of one process is the reference.
  std::string resumed, full;
  ASSERT_EQ(run("train '" + cfg + "' --resume stopped", &resumed), 0) << resumed;
  ASSERT_EQ(run("train '" + cfg + "' --out full", &full), 0) << full;
  EXPECT_EQ(last("stopped").state.epoch, 4);
  EXPECT_LT(max_abs_difference(last("full"), last("stopped")), 1e-5);
}

TEST_F(CliDistributed, AWorkerThatCannotReachItsRendezvousSaysSoInOneLine) {
  std::string log;
  const int code = run("train '" + config(1) + "' --rendezvous-timeout 2", &log,
                       "RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=9");
  EXPECT_EQ(code, 1) << log;
  EXPECT_TRUE(test::contains(log, "seqmatchnet: error: rank 1: rendezvous at 127.0.0.1:9 not complete after 2 s")) << log;
  size_t error_lines = 0;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) error_lines += line.find("error") != std::string::npos;
  EXPECT_EQ(error_lines, 1u) << log;
}

TEST_F(CliDistributed, NprocInsideAWorkerIsRefused) {
  std::string log;
  EXPECT_EQ(run("train '" + config(1) + "' --nproc 2", &log, "RANK=0 WORLD_SIZE=2"), 2) << log;
  EXPECT_TRUE(test::contains(log, "--nproc: RANK and WORLD_SIZE are set")) << log;
}

TEST_F(CliDistributed, BenchTimesAnAllReduceAmongLocalWorkers) {
  std::string log;
  ASSERT_EQ(run("bench --allreduce --nproc 2 --allreduce-size 512 --repeats 3", &log), 0) << log;
  // 512 x 512 float32 = 1 MiB; rank 0 alone prints the row.
  EXPECT_TRUE(test::contains(log, "all_reduce of 1.0 MiB over 2 ranks (Gloo): best ")) << log;
  EXPECT_EQ(log.find("all_reduce of"), log.rfind("all_reduce of")) << log;
  EXPECT_EQ(run("bench --allreduce --nproc 1", &log), 2) << log;
  EXPECT_TRUE(test::contains(log, "--nproc: expected 2 or more with --allreduce")) << log;
}

}  // namespace cli_distributed_test
}  // namespace seqmatchnet
