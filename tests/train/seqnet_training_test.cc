// Training a SeqNet (train/sequence_training.h) with the trainer of the transform: the loss on
// descriptors against a hand computation, and on the simulated route a trained S5 beats its
// initialisation; its checkpoints load back as a SeqNet and a resumed run equals an
// uninterrupted one.

#include "seqmatchnet/train/sequence_training.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "seqmatchnet/eval/evaluate_sequence.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/train/trainer.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

TEST(SeqNetTraining, DescriptorTripletLossByHand) {
  // a = (1, 0), p = (0, 1): d_ap = sqrt(2). n1 = (1, 0): d = 0 -> hinge sqrt(2) + 0.1;
  // n2 = (-1, 0): d = 2 -> hinge max(sqrt(2) - 2 + 0.1, 0) = 0. Mean over the two pairs.
  const torch::Tensor a = torch::tensor({1.0f, 0.0f}).view({1, 2});
  const torch::Tensor p = torch::tensor({0.0f, 1.0f}).view({1, 2});
  const torch::Tensor n = torch::tensor({1.0f, 0.0f, -1.0f, 0.0f}).view({2, 2});
  const double loss = descriptor_triplet_loss(a, p, n, torch::tensor({int64_t{0}, int64_t{0}}), 0.1).item<double>();
  EXPECT_NEAR(loss, (std::sqrt(2.0) + 0.1) / 2.0, 1e-4);
}

class SeqNetOnTheRoute : public test::TempFolderTest {
 protected:
  SeqNetOnTheRoute() : TempFolderTest("seqmatchnet_seqnet_train_") {}

  static DataOptions small_route() {
    DataOptions d;
    d.synthetic.seed = 7;
    d.synthetic.reference_frames = 1200;
    d.synthetic.dim = 32;
    d.splits.train = {{0, 800}, {0, 800}};
    d.splits.test = {{800, 1200}, {800, 1190}};
    d.radius.eval = 4;
    d.radius.train_positive = 4;
    d.radius.train_negative = 20;
    return d;
  }

  TrainerInputs inputs(const Dataset& data, const std::string& run) const {
    TrainerInputs in;
    in.data = &data;
    in.model.kind = ModelKind::kSeqNet;
    in.model.kernel_size = 3;
    in.model.init = TransformInit::kRandom;  // the release's init
    in.train.seq_len = 5;
    in.train.epochs = 3;
    in.train.optimizer = OptimizerKind::kAdam;
    in.train.lr = 0.001;
    in.train.weight_decay = 0;
    in.eval.seq_len = 5;
    in.seed = 123;
    in.run_dir = path(run);
    return in;
  }
};

// Stated margin: on this fixed seed a SeqNet S5 (w = 3) trained 3 epochs lifts test Recall@1 by
// at least 0.15 over the same network at its (random, the release's) initialisation.
TEST_F(SeqNetOnTheRoute, TrainedS5BeatsItsInitialisation) {
  const Dataset data = load_dataset(small_route());
  const TrainerInputs in = inputs(data, "s5");
  torch::manual_seed(in.seed);  // as the trainer seeds before building the model
  const SequenceDescriptor init = make_sequence_descriptor(in.model, 32, in.train.seq_len);
  const SplitData test = *select_split(data, SplitName::kTest, false, in.eval.seq_len);
  const RecallReport before = evaluate_sequence_model(init, test, in.eval, 4, torch::kCPU);
  const TrainReport report = train_model(in);
  ASSERT_TRUE(report.test);
  std::printf("SeqNet S5 test R@1: initialisation %.3f, trained %.3f (raw single %.3f, raw L=5 %.3f)\n", before.at(1),
              report.test->at(1), report.raw_single_test->at(1), report.raw_sequence_test->at(1));
  EXPECT_EQ(report.test->retrieval["mode"], "descriptor");
  EXPECT_GE(report.test->at(1), before.at(1) + 0.15);
  LoadedCheckpoint best = load_checkpoint(path("s5/checkpoints/best.pt"));
  ASSERT_TRUE(best.sequence_descriptor());
  EXPECT_FALSE(best.frame_encoder());
  EXPECT_EQ(best.record.kind, ModelKind::kSeqNet);
  EXPECT_EQ(best.record.kernel_size, 3);
  EXPECT_EQ(best.sequence_descriptor()->conv()->weight.sizes(), (torch::IntArrayRef{32, 32, 3}));
  const std::string message = test::error_of([&] { require_transform(best, "best.pt", "the figures"); });
  EXPECT_EQ(message, "best.pt: a seqnet checkpoint: the figures takes a model.kind transform one");
}

TEST_F(SeqNetOnTheRoute, ResumeEqualsUninterruptedRun) {
  DataOptions d = small_route();
  d.synthetic.reference_frames = 500;
  d.synthetic.dim = 16;
  d.splits.train = {{0, 350}, {0, 350}};
  d.splits.test = {{350, 500}, {350, 490}};
  const Dataset data = load_dataset(d);
  TrainerInputs full = inputs(data, "full");
  full.train.cache_refresh = 120;
  train_model(full);
  TrainerInputs first = full;
  first.run_dir = path("resumed");
  first.train.epochs = 2;
  train_model(first);
  TrainerInputs rest = first;
  rest.train.epochs = 3;
  rest.resume = true;
  train_model(rest);
  LoadedCheckpoint a = load_checkpoint(path("full/checkpoints/last.pt"));
  LoadedCheckpoint b = load_checkpoint(path("resumed/checkpoints/last.pt"));
  ASSERT_TRUE(a.sequence_descriptor() && b.sequence_descriptor());
  EXPECT_TRUE(torch::allclose(a.sequence_descriptor()->conv()->weight, b.sequence_descriptor()->conv()->weight, 1e-6, 1e-7));
  EXPECT_TRUE(torch::allclose(a.sequence_descriptor()->conv()->bias, b.sequence_descriptor()->conv()->bias, 1e-6, 1e-7));
}

TEST(SeqNetTraining, FixedKindsHaveNothingToTrain) {
  DataOptions d;
  d.synthetic.reference_frames = 300;
  d.synthetic.dim = 8;
  const Dataset data = load_dataset(d);
  TrainerInputs in;
  in.data = &data;
  in.model.kind = ModelKind::kDelta;
  in.run_dir = ::testing::TempDir() + "/seqmatchnet_delta_train";
  EXPECT_EQ(test::error_of([&] { train_model(in); }),
            "model.kind: delta has no parameters to train (evaluate it with `seqmatchnet eval CONFIG --set "
            "model.kind=delta`)");
}

}  // namespace
}  // namespace seqmatchnet
