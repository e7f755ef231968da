// load_experiment, resolved_config_yaml and every section's check(): the experiment file as a
// whole.

#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/runtime/device.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "seqmatchnet/common/error.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace experiment_test {

class ExperimentTest : public test::TempFolderTest {
 protected:
  ExperimentTest() : TempFolderTest("seqmatchnet_experiment_") {}
  // The UserError message of load_experiment ("" when it succeeds).
  static std::string load_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
    return test::user_error_message([&] { load_experiment(path, overrides); });
  }
};

bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

TEST_F(ExperimentTest, EmptyFileGivesTheDefaults) {
  const ExperimentOptions o = load_experiment(write_file("empty.yaml", ""), {});
  const ExperimentOptions defaults;
  EXPECT_EQ(o.name, "experiment");
  EXPECT_EQ(o.seed, 123);
  EXPECT_EQ(o.device, "cpu");
  EXPECT_EQ(o.data.source, DataSource::kSynthetic);
  EXPECT_EQ(o.train.epochs, defaults.train.epochs);
  EXPECT_EQ(o.eval.recall_at, defaults.eval.recall_at);
  EXPECT_EQ(resolved_config_yaml(o), resolved_config_yaml(defaults));
}

TEST_F(ExperimentTest, FileValuesAndOverrides) {
  const std::string path = write_file("exp.yaml",
                                      "name: my-run\n"
                                      "seed: 5\n"
                                      "data:\n"
                                      "  synthetic:\n"
                                      "    reference_frames: 500\n"
                                      "    dim: 64\n"
                                      "train:\n"
                                      "  lr: 0.01\n"
                                      "  epochs: 3\n"
                                      "eval:\n"
                                      "  seq_len: 4\n");
  const ExperimentOptions o = load_experiment(
      path, {"train.epochs=7", "eval.recall_at=[1, 2, 3]", "data.synthetic.dim=32", "model.out_dim=16",
             "train.optimizer=adam", "data.radius.eval=2.5"});
  EXPECT_EQ(o.name, "my-run");
  EXPECT_EQ(o.seed, 5);
  EXPECT_EQ(o.data.synthetic.reference_frames, 500);
  EXPECT_EQ(o.data.synthetic.dim, 32);
  EXPECT_DOUBLE_EQ(o.train.lr, 0.01);
  EXPECT_EQ(o.train.epochs, 7);
  EXPECT_EQ(o.train.optimizer, OptimizerKind::kAdam);
  EXPECT_EQ(o.model.out_dim, 16);
  EXPECT_EQ(o.eval.seq_len, 4);
  EXPECT_EQ(o.eval.recall_at, (std::vector<int64_t>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(o.data.radius.eval, 2.5);
  // Untouched keys keep their defaults.
  const ExperimentOptions defaults;
  EXPECT_EQ(o.train.batch_size, defaults.train.batch_size);
  EXPECT_EQ(o.data.synthetic.latent_dim, defaults.data.synthetic.latent_dim);
  EXPECT_EQ(o.eval.radii, defaults.eval.radii);
}

TEST_F(ExperimentTest, LaterOverridesWin) {
  const ExperimentOptions o =
      load_experiment(write_file("exp.yaml", "train:\n  epochs: 3\n"), {"train.epochs=4", "train.epochs=9"});
  EXPECT_EQ(o.train.epochs, 9);
}

TEST_F(ExperimentTest, OverridesAreCheckedLikeTheFile) {
  const std::string path = write_file("exp.yaml", "train:\n  lr: 0.01\n");
  EXPECT_TRUE(starts_with(load_error(path, {"train.lr=-1"}), "train.lr: expected a positive learning rate"))
      << load_error(path, {"train.lr=-1"});
  EXPECT_EQ(load_error(path, {"train.lr"}), "--set train.lr: expected key.path=value");
  EXPECT_TRUE(starts_with(load_error(path, {"train.lrr=1"}), "train.lrr: unknown config key"));
  EXPECT_EQ(load_error(path, {"train.epochs=abc"}), "train.epochs: expected an integer, found 'abc'");
  EXPECT_TRUE(starts_with(load_error(path, {"train.lr.x=1"}), "--set train.lr.x=1: 'lr' is not a section"));
}

TEST_F(ExperimentTest, FileErrorsNameTheFileOrKey) {
  const std::string missing = path("missing.yaml");
  EXPECT_EQ(load_error(missing), missing + ": config file not found");

  const std::string syntax = write_file("syntax.yaml", "train: {lr: 0.1\n");
  EXPECT_TRUE(starts_with(load_error(syntax), syntax + ":")) << load_error(syntax);

  EXPECT_TRUE(starts_with(load_error(write_file("typo.yaml", "train:\n  lrr: 1\n")), "train.lrr: unknown config key"));
  EXPECT_TRUE(starts_with(load_error(write_file("top.yaml", "trian: {}\n")), "trian: unknown config key"));
  EXPECT_EQ(load_error(write_file("type.yaml", "eval:\n  seq_len: [5]\n")),
            "eval.seq_len: expected an integer, found a list");
  EXPECT_EQ(load_error(write_file("section.yaml", "data: files\n")), "data: expected a mapping of keys, found 'files'");
  EXPECT_TRUE(starts_with(load_error(write_file("enum.yaml", "train:\n  loss: foo\n")),
                          "train.loss: expected single or seqmatch"));
  EXPECT_TRUE(starts_with(load_error(write_file("range.yaml", "data:\n  synthetic:\n    dim: 0\n")),
                          "data.synthetic.dim: expected"));
}

TEST_F(ExperimentTest, NonScalarKeyIsAUserErrorNamingTheFile) {
  const std::string path = write_file("key.yaml", "? [a, b]\n: 1\n");
  const std::string message = load_error(path);
  EXPECT_FALSE(message.empty());
  EXPECT_NE(message.find(path), std::string::npos) << message;
}

// ---- resolved_config_yaml -------------------------------------------------------------------

TEST_F(ExperimentTest, ResolvedDefaultsReloadToTheSameText) {
  const std::string text = resolved_config_yaml(ExperimentOptions{});
  for (const char* key : {"name:", "seed:", "device:", "threads:", "data:", "synthetic:", "reference_frames:",
                          "splits:", "radius:", "model:", "out_dim:", "train:", "hard_candidates:", "eval:",
                          "recall_at:", "radii:"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key << " missing from\n" << text;
  }
  const ExperimentOptions back = load_experiment(write_file("resolved.yaml", text), {});
  EXPECT_EQ(resolved_config_yaml(back), text);
}

TEST_F(ExperimentTest, ResolvedNonDefaultsReloadToTheSameValues) {
  ExperimentOptions o;
  o.name = "round trip";
  o.seed = 0;
  o.threads = 2;
  o.data.source = DataSource::kFiles;
  o.data.reference = {"ref.h5:/desc", "ref_pos.csv", "ref_bounds.npy"};
  o.data.query = {"q.npy", "q_pos.npy", ""};
  o.data.splits.train = {{0, 100}, {0, 90}};
  o.data.splits.test = {{100, 200}, {90, 180}};
  o.data.radius.eval = 0.1;
  o.data.radius.train_positive = 7.25;
  o.data.radius.train_negative = 1e3;
  o.data.synthetic.noise = 1.0 / 3.0;
  o.model.init = TransformInit::kRandom;
  o.model.out_dim = 64;
  o.train.lr = 1e-4;
  o.train.momentum = 0.0;
  o.train.loss = TripletMetric::kSingle;
  o.eval.recall_at = {1, 10};
  o.eval.radii = {};
  o.check();

  const std::string text = resolved_config_yaml(o);
  const ExperimentOptions back = load_experiment(write_file("resolved.yaml", text), {});
  EXPECT_EQ(back.name, o.name);
  EXPECT_EQ(back.seed, 0);
  EXPECT_EQ(back.threads, 2);
  EXPECT_EQ(back.data.source, DataSource::kFiles);
  EXPECT_EQ(back.data.reference.descriptors, "ref.h5:/desc");
  EXPECT_EQ(back.data.reference.positions, "ref_pos.csv");
  EXPECT_EQ(back.data.reference.seq_bounds, "ref_bounds.npy");
  EXPECT_EQ(back.data.query.seq_bounds, "");
  EXPECT_EQ(back.data.splits.train.reference, (std::vector<int64_t>{0, 100}));
  EXPECT_EQ(back.data.splits.test.query, (std::vector<int64_t>{90, 180}));
  EXPECT_FALSE(back.data.splits.val.is_set());
  EXPECT_EQ(back.data.radius.eval, 0.1);
  EXPECT_EQ(back.data.radius.train_positive, 7.25);
  EXPECT_EQ(back.data.synthetic.noise, 1.0 / 3.0);  // exact
  EXPECT_EQ(back.model.init, TransformInit::kRandom);
  EXPECT_EQ(back.model.out_dim, 64);
  EXPECT_EQ(back.train.lr, 1e-4);
  EXPECT_EQ(back.train.momentum, 0.0);
  EXPECT_EQ(back.train.loss, TripletMetric::kSingle);
  EXPECT_EQ(back.eval.recall_at, (std::vector<int64_t>{1, 10}));
  EXPECT_TRUE(back.eval.radii.empty());
  EXPECT_EQ(resolved_config_yaml(back), text);
}

TEST_F(ExperimentTest, ResolvedConfigWithOverridesReloadsWithoutThem) {
  const std::string path = write_file("exp.yaml", "train:\n  epochs: 3\n");
  const ExperimentOptions o = load_experiment(path, {"train.epochs=8", "eval.seq_len=2"});
  const ExperimentOptions back = load_experiment(write_file("resolved.yaml", resolved_config_yaml(o)), {});
  EXPECT_EQ(back.train.epochs, 8);
  EXPECT_EQ(back.eval.seq_len, 2);
}

// ---- check() ----------------------------------------------------------------------------------

// ExperimentOptions::check() on the defaults with one change; the UserError message.
std::string check_error(const std::function<void(ExperimentOptions&)>& change) {
  ExperimentOptions o;
  change(o);
  return test::user_error_message([&] { o.check(); });
}

TEST(ExperimentCheckTest, DefaultsAreValid) { EXPECT_EQ(check_error([](ExperimentOptions&) {}), ""); }

struct BadValue {
  const char* key;  // the message must start with "<key>: expected"
  std::function<void(ExperimentOptions&)> change;
};

void expect_rejected(const std::vector<BadValue>& cases) {
  for (const BadValue& c : cases) {
    const std::string message = check_error(c.change);
    EXPECT_TRUE(starts_with(message, std::string(c.key) + ": expected")) << c.key << " -> '" << message << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(ExperimentCheckTest, TopLevelRejectsBadValues) {
  expect_rejected({
      {"name", [](ExperimentOptions& o) { o.name = ""; }},
      {"seed", [](ExperimentOptions& o) { o.seed = -1; }},
      {"device", [](ExperimentOptions& o) { o.device = "gpu"; }},
      {"threads", [](ExperimentOptions& o) { o.threads = -2; }},
  });
}

TEST(ExperimentCheckTest, DataRejectsBadValues) {
  expect_rejected({
      {"data.reference.descriptors", [](ExperimentOptions& o) { o.data.source = DataSource::kFiles; }},
      {"data.query.positions",
       [](ExperimentOptions& o) {
         o.data.source = DataSource::kFiles;
         o.data.reference = {"r.npy", "rp.npy", ""};
         o.data.query = {"q.npy", "", ""};
       }},
      {"data.splits.test.reference", [](ExperimentOptions& o) { o.data.splits.test = {{5, 5}, {0, 5}}; }},
      {"data.splits.train.query", [](ExperimentOptions& o) { o.data.splits.train = {{0, 5}, {-1, 5}}; }},
      {"data.splits.val.reference", [](ExperimentOptions& o) { o.data.splits.val = {{0, 5, 9}, {0, 5}}; }},
      {"data.splits.val.query", [](ExperimentOptions& o) { o.data.splits.val = {{0, 5}, {}}; }},
      {"data.radius.eval", [](ExperimentOptions& o) { o.data.radius.eval = 0; }},
      {"data.radius.train_positive", [](ExperimentOptions& o) { o.data.radius.train_positive = -1; }},
      {"data.radius.train_negative", [](ExperimentOptions& o) { o.data.radius.train_negative = 5; }},
  });
}

TEST(ExperimentCheckTest, SyntheticRejectsBadValues) {
  expect_rejected({
      {"data.synthetic.dim", [](ExperimentOptions& o) { o.data.synthetic.dim = 0; }},
      {"data.synthetic.reference_frames", [](ExperimentOptions& o) { o.data.synthetic.reference_frames = 5; }},
      {"data.synthetic.latent_dim", [](ExperimentOptions& o) { o.data.synthetic.latent_dim = 1; }},
      {"data.synthetic.frame_spacing", [](ExperimentOptions& o) { o.data.synthetic.frame_spacing = 0; }},
      {"data.synthetic.noise", [](ExperimentOptions& o) { o.data.synthetic.noise = -0.1; }},
      {"data.synthetic.corrupt_prob", [](ExperimentOptions& o) { o.data.synthetic.corrupt_prob = 1.5; }},
      {"data.synthetic.num_sequences", [](ExperimentOptions& o) { o.data.synthetic.num_sequences = 0; }},
      {"data.synthetic.condition_rank", [](ExperimentOptions& o) { o.data.synthetic.condition_rank = 1000; }},
  });
}

TEST(ExperimentCheckTest, SyntheticIsNotCheckedForFilesSource) {
  EXPECT_EQ(check_error([](ExperimentOptions& o) {
              o.data.source = DataSource::kFiles;
              o.data.reference = {"r.npy", "rp.npy", ""};
              o.data.query = {"q.npy", "qp.npy", ""};
              o.data.synthetic.dim = 0;  // unused
            }),
            "");
}

TEST(ExperimentCheckTest, ModelRejectsBadValues) {
  expect_rejected({
      {"model.out_dim", [](ExperimentOptions& o) { o.model.out_dim = -1; }},
  });
}

TEST(ExperimentCheckTest, TrainRejectsBadValues) {
  expect_rejected({
      {"train.seq_len", [](ExperimentOptions& o) { o.train.seq_len = 0; }},
      {"train.margin", [](ExperimentOptions& o) { o.train.margin = 0; }},
      {"train.epochs", [](ExperimentOptions& o) { o.train.epochs = 0; }},
      {"train.batch_size", [](ExperimentOptions& o) { o.train.batch_size = 0; }},
      {"train.negatives", [](ExperimentOptions& o) { o.train.negatives = 0; }},
      {"train.negative_pool", [](ExperimentOptions& o) { o.train.negative_pool = 0; }},
      {"train.hard_candidates", [](ExperimentOptions& o) { o.train.hard_candidates = o.train.negatives - 1; }},
      {"train.cache_refresh", [](ExperimentOptions& o) { o.train.cache_refresh = 0; }},
      {"train.lr", [](ExperimentOptions& o) { o.train.lr = -1; }},
      {"train.momentum", [](ExperimentOptions& o) { o.train.momentum = 1.0; }},
      {"train.weight_decay", [](ExperimentOptions& o) { o.train.weight_decay = -0.5; }},
      {"train.lr_step", [](ExperimentOptions& o) { o.train.lr_step = 0; }},
      {"train.lr_gamma", [](ExperimentOptions& o) { o.train.lr_gamma = 1.5; }},
      {"train.patience", [](ExperimentOptions& o) { o.train.patience = -1; }},
      {"train.velocities", [](ExperimentOptions& o) { o.train.velocities = {0.5, -1}; }},
      {"train.velocities", [](ExperimentOptions& o) { o.train.velocities = {}; }},
  });
}

TEST(ExperimentCheckTest, EvalRejectsBadValues) {
  expect_rejected({
      {"eval.seq_len", [](ExperimentOptions& o) { o.eval.seq_len = 0; }},
      {"eval.recall_at", [](ExperimentOptions& o) { o.eval.recall_at = {}; }},
      {"eval.recall_at", [](ExperimentOptions& o) { o.eval.recall_at = {0, 5}; }},
      {"eval.recall_at", [](ExperimentOptions& o) { o.eval.recall_at = {5, 1}; }},
      {"eval.radii", [](ExperimentOptions& o) { o.eval.radii = {1, -2}; }},
      {"eval.velocities", [](ExperimentOptions& o) { o.eval.velocities = {}; }},
      {"eval.velocities", [](ExperimentOptions& o) { o.eval.velocities = {1, 0}; }},
      {"eval.velocities", [](ExperimentOptions& o) { o.eval.velocities = {-1.5}; }},
      {"eval.velocities", [](ExperimentOptions& o) { o.eval.velocities = {std::nan("")}; }},
      {"eval.velocities", [](ExperimentOptions& o) { o.eval.velocities = {HUGE_VAL}; }},
  });
}

// A velocity list from the file: one line naming eval.velocities for a bad value (the reader
// already refuses .nan as a number, naming the element).
TEST_F(ExperimentTest, VelocitiesReadFromTheFileAndRejectedByName) {
  const std::string path = write_file("exp.yaml", "eval:\n  velocities: [1, 1.5, 2]\n");
  EXPECT_EQ(load_experiment(path, {}).eval.velocities, (std::vector<double>{1, 1.5, 2}));
  EXPECT_EQ(load_experiment(write_file("empty.yaml", ""), {}).eval.velocities, std::vector<double>{1.0});
  for (const char* bad : {"[]", "[1, 0]", "[.nan]", "[-2]"}) {
    const std::string message = load_error(write_file("bad.yaml", std::string("eval:\n  velocities: ") + bad + "\n"));
    EXPECT_TRUE(starts_with(message, "eval.velocities")) << bad << ": " << message;
    EXPECT_NE(message.find("expected"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(ExperimentCheckTest, MessagesShowTheBadValue) {
  EXPECT_NE(check_error([](ExperimentOptions& o) { o.data.synthetic.dim = 0; }).find("got 0"), std::string::npos);
  EXPECT_NE(check_error([](ExperimentOptions& o) { o.eval.seq_len = -3; }).find("got -3"), std::string::npos);
}

// ---- typed choices --------------------------------------------------------------------------

// Every choice key rejects an unknown spelling with one line naming the key, the allowed values
// and the text given (the types make a bad value impossible after reading).
TEST_F(ExperimentTest, EveryChoiceKeyListsItsAllowedValues) {
  const std::string path = write_file("exp.yaml", "name: choices\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"data.source", "synthetic, files or seqnet-release"},
      {"model.init", "identity or random"},
      {"match.aggregation", "shifted or conv2d"},
      {"train.loss", "single or seqmatch"},
      {"train.mining", "single or seqmatch"},
      {"train.optimizer", "sgd or adam"},
      {"eval.shortlist.index", "flat, ivf or hnsw"},
      {"train.precision", "auto, fp32 or bf16"},
      {"data.describe.precision", "auto, fp32 or bf16"},
  };
  for (const auto& [key, allowed] : cases) {
    EXPECT_EQ(load_error(path, {key + "=bogus"}), key + ": expected " + allowed + ", got 'bogus'");
  }
  const ExperimentOptions o =
      load_experiment(path, {"match.aggregation=conv2d", "eval.shortlist.index=ivf", "data.describe.precision=fp32"});
  EXPECT_EQ(o.match.aggregation, Aggregation::kConv2d);
  EXPECT_EQ(o.eval.shortlist.index, ShortlistIndex::kIvf);
  EXPECT_EQ(o.data.describe.precision, Precision::kFp32);
  EXPECT_EQ(ExperimentOptions{}.data.describe.precision, Precision::kAuto);
  EXPECT_NE(resolved_config_yaml(o).find("aggregation: conv2d"), std::string::npos);
}

// ---- devices ----------------------------------------------------------------------------------

TEST(ExperimentDeviceTest, CpuAndUnavailableCuda) {
  EXPECT_EQ(resolve_device("cpu"), torch::Device(torch::kCPU));
  if (!torch::cuda::is_available()) {
    try {
      resolve_device("cuda");
      FAIL() << "expected a UserError";
    } catch (const UserError& e) {
      EXPECT_TRUE(starts_with(e.what(), "device: ")) << e.what();
    }
  }
}

}  // namespace experiment_test
}  // namespace seqmatchnet
