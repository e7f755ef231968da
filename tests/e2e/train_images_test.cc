// The image model trained end to end with the sequence loss, in process: on a made-up route whose
// query drives it with inverted contrast (night against day), the raw patch-normalised pixels
// and an untrained CNN place almost nothing, the trained CNN most queries; an interrupted and
// resumed run (augmented, in micro-batches) ends with an uninterrupted run's weights; on the
// shared Nordland frames the CNN beats the raw descriptors.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/model/cnn_encoder.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/train/trainer.h"

namespace seqmatchnet {
namespace train_images_test {

namespace fs = std::filesystem;

// A route of `frames` frames, 16 x 32 grey: frame i is the window at column 3 i of a smooth
// random texture (consecutive frames overlap, as a camera moving forwards); the query sees the
// same places one column later with the contrast inverted and noise added.
Dataset inverted_route(int64_t frames) {
  torch::manual_seed(21);
  const int64_t h = 16, w = 32, width = w + 3 * frames + 2;
  torch::Tensor world = torch::rand({1, 1, h, width}) * 255;
  world = torch::avg_pool2d(torch::nn::functional::pad(world, torch::nn::functional::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReplicate)),
                            3, 1)
              .squeeze();
  torch::Tensor reference = torch::empty({frames, h, w, 1}, torch::kUInt8), query = torch::empty({frames, h, w, 1}, torch::kUInt8);
  for (int64_t i = 0; i < frames; ++i) {
    reference[i] = world.narrow(1, 3 * i, w).round().to(torch::kUInt8).unsqueeze(-1);
    const torch::Tensor night = 255 - world.narrow(1, 3 * i + 1, w) + torch::randn({h, w}) * 12;
    query[i] = night.clamp(0, 255).round().to(torch::kUInt8).unsqueeze(-1);
  }
  Dataset data;
  Matrix<double> positions(frames, 1);
  for (int64_t i = 0; i < frames; ++i) positions(i, 0) = static_cast<double>(i);
  data.reference = make_traversal("reference", patchnorm_of_pixels(reference, 8, "reference"), positions, {});
  data.reference.pixels = reference;
  data.query = make_traversal("query", patchnorm_of_pixels(query, 8, "query"), positions, {});
  data.query.pixels = query;
  data.options.source = DataSource::kFiles;
  data.options.splits.train = {{0, frames * 2 / 3}, {0, frames * 2 / 3}};
  data.options.splits.test = {{frames * 2 / 3, frames}, {frames * 2 / 3, frames}};
  data.options.radius.eval = 1;
  data.options.radius.train_positive = 1;
  data.options.radius.train_negative = 6;
  return data;
}

TrainerInputs cnn_inputs(const Dataset& data, const std::string& dir) {
  TrainerInputs in;
  in.data = &data;
  in.model.kind = ModelKind::kCnn;
  in.model.cnn.channels = {8, 16, 16};
  in.train.seq_len = 3;
  in.train.epochs = 3;
  in.train.optimizer = OptimizerKind::kAdam;
  in.train.lr = 0.001;
  in.train.weight_decay = 0;
  in.train.negative_pool = 100;
  in.eval.seq_len = 3;
  in.seed = 123;
  in.run_dir = dir;
  return in;
}

struct TrainImages : ::testing::Test {
  void SetUp() override {
    root = fs::temp_directory_path() / ("seqmatchnet_train_images_" + std::to_string(::getpid()));
    fs::create_directories(root);
  }
  void TearDown() override { fs::remove_all(root); }
  fs::path root;
};

// Margins on this fixed seed: the trained CNN's test Recall@1 (L = 3) at least 0.4 above the raw
// descriptors' and 0.3 above the same CNN untrained.
TEST_F(TrainImages, ACnnLearnsANightRouteThatRawPixelsAndAnUntrainedCnnCannotPlace) {
  const Dataset data = inverted_route(300);
  TrainerInputs in = cnn_inputs(data, (root / "run").string());
  in.train.epochs = 10;
  const TrainReport report = train_model(in);
  ASSERT_TRUE(report.test && report.raw_sequence_test);
  torch::manual_seed(in.seed);  // the trainer's initialisation
  CnnEncoder untrained(in.model.cnn, 16, 32, 0);
  untrained->eval();
  const SplitData test = *select_split(data, SplitName::kTest, false, 3);
  const RecallReport before = evaluate(untrained, test, in.eval, 1, torch::kCPU);
  std::printf("raw L=3 R@1 %.3f, untrained CNN %.3f, trained CNN %.3f\n", report.raw_sequence_test->at(1),
              before.at(1), report.test->at(1));
  EXPECT_GE(report.test->at(1), report.raw_sequence_test->at(1) + 0.4);
  EXPECT_GE(report.test->at(1), before.at(1) + 0.3);
  EXPECT_EQ(load_checkpoint((root / "run/checkpoints/best.pt").string()).record.kind, ModelKind::kCnn);
}

// A stop request before every run: one step each, augmented frames in micro-batches of 40; the
// resumed run must end with the uninterrupted run's weights and losses.
TEST_F(TrainImages, InterruptedAfterEveryStepAndResumedEqualsUninterrupted) {
  const Dataset data = inverted_route(60);
  TrainerInputs full = cnn_inputs(data, (root / "full").string());
  full.model.cnn.channels = {4, 8};
  full.train.epochs = 2;
  full.train.batch_size = 8;
  full.train.cache_refresh = 20;
  full.train.frames_per_pass = 40;
  full.train.augment.brightness = 0.1;
  full.train.augment.shift = 1;
  const TrainReport uninterrupted = train_model(full);
  TrainerInputs piecewise = full;
  piecewise.run_dir = (root / "piecewise").string();
  TrainReport last;
  int runs = 0;
  for (; runs < 100; ++runs) {
    request_stop();
    last = train_model(piecewise);
    clear_stop_request();
    piecewise.resume = true;
    if (!last.interrupted) break;
  }
  ASSERT_FALSE(last.interrupted);
  EXPECT_GT(runs, 4);
  ASSERT_EQ(last.history.size(), uninterrupted.history.size());
  for (size_t e = 0; e < last.history.size(); ++e) {
    EXPECT_DOUBLE_EQ(last.history[e]["loss"].get<double>(), uninterrupted.history[e]["loss"].get<double>()) << e;
  }
  const LoadedCheckpoint a = load_checkpoint((root / "full/checkpoints/last.pt").string());
  const LoadedCheckpoint b = load_checkpoint((root / "piecewise/checkpoints/last.pt").string());
  const std::vector<torch::Tensor> pa = a.model->parameters(), pb = b.model->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::allclose(pa[i], pb[i], 1e-6, 1e-7)) << i;
}

// Real data: a small CNN, one epoch on 600 training queries of the Nordland pixels of
// data/nordland-64x32, beats the raw patch-normalised descriptors at L = 5 by 0.05 Recall@1 on
// the test frames 1500..1800 (the raw ones give 0.780).
TEST_F(TrainImages, OnTheNordlandPixelsACnnBeatsTheRawDescriptors) {
  const std::string frames = SEQMATCHNET_SOURCE_DIR "/data/nordland-64x32";
  DataOptions d;
  d.source = DataSource::kFiles;
  d.reference = {"", frames + "/summer_positions.npy", "", "", frames + "/summer_pixels.npy"};
  d.query = {"", frames + "/winter_positions.npy", "", "", frames + "/winter_pixels.npy"};
  d.splits.train = {{20, 620}, {20, 620}};
  d.splits.test = {{1500, 1800}, {1500, 1800}};
  d.radius.eval = 2;
  d.radius.train_positive = 2;
  d.radius.train_negative = 10;
  const Dataset data = load_dataset(d);
  TrainerInputs in = cnn_inputs(data, (root / "nordland").string());
  in.model.cnn.channels = {16, 32, 32};
  in.train.seq_len = 5;
  in.eval.seq_len = 5;
  in.train.epochs = 1;
  in.train.lr = 0.0003;
  in.train.negative_pool = 1000;
  const TrainReport report = train_model(in);
  ASSERT_TRUE(report.test && report.raw_sequence_test);
  std::printf("Nordland: raw L=5 R@1 %.3f, CNN %.3f\n", report.raw_sequence_test->at(1), report.test->at(1));
  EXPECT_NEAR(report.raw_sequence_test->at(1), 0.780, 0.002);  // the pixels' patchnorm is the published one
  EXPECT_GE(report.test->at(1), report.raw_sequence_test->at(1) + 0.05);
}

}  // namespace train_images_test
}  // namespace seqmatchnet
