// The comparison methods from the command line: eval of the fixed Smoothing and Delta
// descriptors without a checkpoint, a SeqNet trained, evaluated, exported; hierarchical
// retrieval with it as the shortlist; bad model keys as one-line errors.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

class CliSequenceModels : public test::TempFolderTest {
 protected:
  CliSequenceModels() : TempFolderTest("seqmatchnet_cli_sequence_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    write_file("route.yaml",
               "name: route\n"
               "data:\n  synthetic: {seed: 3, reference_frames: 500, dim: 16}\n"
               "  splits:\n    train: {reference: [0, 300], query: [0, 300]}\n"
               "    test: {reference: [300, 500], query: [300, 490]}\n"
               "  radius: {eval: 4, train_positive: 4, train_negative: 20}\n"
               "train: {epochs: 1, optimizer: adam, lr: 0.001, weight_decay: 0}\n");
  }

  // Runs the binary in the test folder; exit code and output.
  int run(const std::string& args, std::string* log) {
    const std::string out = path("output.txt");
    const std::string cmd = "cd '" + dir().string() + "' && '" SEQMATCHNET_BINARY "' " + args + " > '" + out + "' 2>&1";
    const int status = std::system(cmd.c_str());
    std::ifstream in(out);
    *log = std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  nlohmann::json metrics(const std::string& run_dir) {
    std::ifstream in(path(run_dir + "/metrics.json"));
    return nlohmann::json::parse(in);
  }

  // The last line of `log`, which must be the one error line.
  static std::string error_line(const std::string& log) {
    std::string last = log.substr(0, log.find_last_not_of('\n') + 1);
    return last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  }
};

TEST_F(CliSequenceModels, FixedDescriptorsEvaluateWithoutACheckpoint) {
  std::string log;
  for (const std::string kind : {"smoothing", "delta"}) {
    ASSERT_EQ(run("eval route.yaml --set model.kind=" + kind + " --out ev_" + kind, &log), 0) << log;
    EXPECT_TRUE(test::contains(log, "\n" + kind + " (test split, L=5")) << log;
    const nlohmann::json m = metrics("ev_" + kind);
    EXPECT_EQ(m["retrieval"]["mode"], "descriptor");
    EXPECT_EQ(m["retrieval"]["model_kind"], kind);
    EXPECT_GT(m["recall"]["1"].get<double>(), 0.0);
  }
  ASSERT_EQ(run("export --fixed delta --dim 16 --seq-len 5 --out delta.pt", &log), 0) << log;
  EXPECT_TRUE(fs::exists(path("delta.pt")));
}

TEST_F(CliSequenceModels, SeqNetTrainsEvaluatesExportsAndShortlists) {
  std::string log;
  ASSERT_EQ(run("train route.yaml --set model.kind=seqnet --set model.kernel_size=3 --out s5", &log), 0) << log;
  ASSERT_EQ(run("eval route.yaml --checkpoint s5/checkpoints/best.pt --out ev_s5", &log), 0) << log;
  EXPECT_TRUE(test::contains(log, "\nseqnet (test split")) << log;
  EXPECT_EQ(metrics("ev_s5")["retrieval"]["mode"], "descriptor");
  ASSERT_EQ(run("export --checkpoint s5/checkpoints/best.pt --out s5.pt", &log), 0) << log;
  EXPECT_TRUE(fs::exists(path("s5.pt")));
  // HVPR: the SeqNet's top 20 re-ranked by raw sequence matching; the run folder names the shortlist.
  ASSERT_EQ(run("eval route.yaml --set eval.hierarchical.shortlist=s5 --out ev_hvpr", &log), 0) << log;
  const nlohmann::json m = metrics("ev_hvpr");
  EXPECT_EQ(m["retrieval"]["mode"], "hierarchical");
  EXPECT_EQ(m["retrieval"]["shortlist_k"], 20);
  EXPECT_EQ(m["retrieval"]["reranking_model"], "raw descriptors");
  // A SeqNet checkpoint where a transform is needed.
  EXPECT_EQ(run("figures route.yaml --checkpoint s5/checkpoints/best.pt --out fig", &log), 2) << log;
  EXPECT_TRUE(test::contains(error_line(log), "model.kind")) << log;
}

TEST_F(CliSequenceModels, BadModelKeysAreOneLineErrorsNamingTheKey) {
  std::string log;
  EXPECT_EQ(run("eval route.yaml --set model.kind=seqnet --out ev", &log), 2);
  EXPECT_EQ(error_line(log), "seqmatchnet: error: model.kind: seqnet is learnt: evaluate a trained one with --checkpoint "
                             "(the raw descriptors are model.kind transform without one)")
      << log;
  EXPECT_EQ(run("eval route.yaml --set model.kind=smooth --out ev", &log), 2);
  EXPECT_TRUE(test::contains(error_line(log), "model.kind: expected transform, smoothing, delta, seqnet, cnn or image_model, got 'smooth'"))
      << log;
  EXPECT_EQ(run("train route.yaml --set model.kind=smoothing --out tr", &log), 2);
  EXPECT_TRUE(test::contains(error_line(log), "model.kind: smoothing has no parameters to train")) << log;
  EXPECT_EQ(run("eval route.yaml --set eval.hierarchical.shortlist=nowhere --out ev", &log), 2);
  EXPECT_TRUE(test::contains(error_line(log), "eval.hierarchical.shortlist: expected smoothing, delta, a SeqNet")) << log;
  EXPECT_FALSE(fs::exists(path("ev")));
}

}  // namespace
}  // namespace seqmatchnet
