// End to end on the embedded simulator: training with sequence-matching loss and mining beats
// the raw descriptors, and an interrupted run resumed from its checkpoint ends exactly where an
// uninterrupted one does.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <unistd.h>

#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/train/trainer.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

DataOptions small_route() {
  DataOptions d;
  d.source = DataSource::kSynthetic;
  d.synthetic.seed = 7;
  d.synthetic.reference_frames = 2000;
  d.synthetic.dim = 64;
  d.splits.train = {{0, 1400}, {0, 1400}};
  d.splits.test = {{1400, 2000}, {1400, 1990}};
  d.radius.eval = 4;
  d.radius.train_positive = 4;
  d.radius.train_negative = 20;
  return d;
}

TrainerInputs small_route_inputs(const Dataset& data, const std::string& dir) {
  TrainerInputs in;
  in.data = &data;
  in.train.seq_len = 5;
  in.train.epochs = 3;
  in.train.optimizer = OptimizerKind::kAdam;
  in.train.lr = 0.0005;
  in.train.weight_decay = 0;
  in.eval.seq_len = 5;
  in.seed = 123;
  in.run_dir = dir;
  return in;
}

struct TrainSynthetic : ::testing::Test {
  void SetUp() override {
    root = fs::temp_directory_path() / ("seqmatchnet_train_" + std::to_string(::getpid()));
    fs::create_directories(root);
  }
  void TearDown() override { fs::remove_all(root); }
  fs::path root;
};

// Margin stated in the spirit: at L = 5 on this fixed seed, the trained transform must
// lift test Recall@1 by at least 0.10 over the raw descriptors.
TEST_F(TrainSynthetic, SeqMatchTrainingBeatsRawDescriptorsAtL5) {
  DataOptions options = small_route();
  const Dataset data = load_dataset(options);
  const TrainerInputs in = small_route_inputs(data, (root / "run").string());
  const TrainReport report = train_model(in);
  ASSERT_TRUE(report.test && report.raw_sequence_test && report.raw_single_test);
  const double raw1 = report.raw_sequence_test->at(1), trained1 = report.test->at(1);
  std::printf("raw L=1 R@1 %.3f, raw L=5 R@1 %.3f, trained L=5 R@1 %.3f\n", report.raw_single_test->at(1), raw1,
              trained1);
  EXPECT_GT(report.raw_sequence_test->at(1), report.raw_single_test->at(1));  // sequence matching helps
  EXPECT_GE(trained1, raw1 + 0.10);
  EXPECT_EQ(report.history.size(), 3u);
  EXPECT_TRUE(fs::exists(root / "run/checkpoints/best.pt"));
  EXPECT_TRUE(fs::exists(root / "run/checkpoints/last.pt"));
  for (const auto& entry : fs::directory_iterator(root / "run/checkpoints")) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << "temporary file left: " << entry.path();
  }
}

TEST_F(TrainSynthetic, ResumeEqualsUninterruptedRun) {
  DataOptions options = small_route();
  options.synthetic.reference_frames = 600;
  options.synthetic.dim = 16;
  options.splits.train = {{0, 400}, {0, 400}};
  options.splits.test = {{400, 600}, {400, 590}};
  const Dataset data = load_dataset(options);

  TrainerInputs full = small_route_inputs(data, (root / "full").string());
  full.train.cache_refresh = 150;  // several refreshes per epoch
  full.train.epochs = 3;
  train_model(full);

  TrainerInputs first = full;
  first.run_dir = (root / "resumed").string();
  first.train.epochs = 2;  // "interrupted" after epoch 2
  train_model(first);
  TrainerInputs rest = first;
  rest.train.epochs = 3;
  rest.resume = true;
  const TrainReport resumed = train_model(rest);
  EXPECT_EQ(resumed.history.size(), 3u);

  LoadedCheckpoint a = load_checkpoint((root / "full/checkpoints/last.pt").string());
  LoadedCheckpoint b = load_checkpoint((root / "resumed/checkpoints/last.pt").string());
  EXPECT_EQ(a.state.epoch, 3);
  EXPECT_EQ(b.state.epoch, 3);
  EXPECT_TRUE(torch::allclose(a.transform()->linear()->weight, b.transform()->linear()->weight, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(a.transform()->linear()->bias, b.transform()->linear()->bias, 1e-5, 1e-6));
  // And training moved the weights away from the identity start.
  EXPECT_GT((a.transform()->linear()->weight - torch::eye(16)).abs().max().item<double>(), 1e-3);
}

// A stop request (what SIGTERM sets) before every run: each run trains one step, saves its
// position inside the epoch and returns; resuming over and over must end with the weights,
// history and best epoch of one uninterrupted run.
TEST_F(TrainSynthetic, InterruptedAfterEveryStepAndResumedEqualsUninterruptedRun) {
  DataOptions options = small_route();
  options.synthetic.reference_frames = 300;
  options.synthetic.dim = 8;
  options.splits.train = {{0, 200}, {0, 200}};
  options.splits.val = {{200, 300}, {200, 290}};
  options.splits.test = {};
  const Dataset data = load_dataset(options);
  TrainerInputs full = small_route_inputs(data, (root / "full").string());
  full.train.epochs = 2;
  full.train.batch_size = 64;
  full.train.cache_refresh = 90;  // chunks of 90 queries: several chunks, several steps each
  full.train.negative_pool = 100;
  const TrainReport uninterrupted = train_model(full);

  TrainerInputs piecewise = full;
  piecewise.run_dir = (root / "piecewise").string();
  int runs = 0, mid_epoch_checkpoints = 0;
  TrainReport last;
  for (; runs < 200; ++runs) {
    request_stop();
    last = train_model(piecewise);
    clear_stop_request();
    piecewise.resume = true;
    if (!last.interrupted) break;
    if (load_checkpoint((root / "piecewise/checkpoints/last.pt").string()).state.mid_epoch()) ++mid_epoch_checkpoints;
  }
  ASSERT_FALSE(last.interrupted);
  EXPECT_GT(mid_epoch_checkpoints, 4) << "the stops should land inside epochs";
  EXPECT_EQ(last.best_epoch, uninterrupted.best_epoch);
  ASSERT_EQ(last.history.size(), uninterrupted.history.size());
  for (size_t e = 0; e < last.history.size(); ++e) {
    EXPECT_DOUBLE_EQ(last.history[e]["loss"].get<double>(), uninterrupted.history[e]["loss"].get<double>()) << e;
    EXPECT_EQ(last.history[e]["triplets"], uninterrupted.history[e]["triplets"]) << e;
  }
  LoadedCheckpoint a = load_checkpoint((root / "full/checkpoints/last.pt").string());
  LoadedCheckpoint b = load_checkpoint((root / "piecewise/checkpoints/last.pt").string());
  EXPECT_TRUE(torch::allclose(a.transform()->linear()->weight, b.transform()->linear()->weight, 1e-6, 1e-7));
  EXPECT_TRUE(torch::allclose(a.transform()->linear()->bias, b.transform()->linear()->bias, 1e-6, 1e-7));
  EXPECT_FALSE(b.state.mid_epoch());
  EXPECT_DOUBLE_EQ(last.val->at(1), uninterrupted.val->at(1));
}

}  // namespace
}  // namespace seqmatchnet
