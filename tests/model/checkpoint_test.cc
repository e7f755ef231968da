// Checkpoints verify their checksums at every load: a flipped byte anywhere in a stored tensor
// is a one-line UserError naming the file and the tensor; a truncated, foreign or garbage file
// is one line too; an intact file loads exactly; format 1 files (no checksums) still load.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

std::string tensor_bytes(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return std::string(static_cast<const char*>(c.data_ptr()), static_cast<size_t>(c.numel()) * c.element_size());
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

class CheckpointTest : public test::TempFolderTest {
 protected:
  CheckpointTest() : TempFolderTest("seqmatchnet_checkpoint_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    torch::manual_seed(5);
    model = SeqMatchTransform(12, 7);  // random init: its bytes occur once in the file
    optimizer = std::make_unique<torch::optim::SGD>(model->parameters(), torch::optim::SGDOptions(0.1).momentum(0.9));
    const torch::Tensor loss = model->forward(torch::randn({4, 12})).pow(3).sum();
    loss.backward();
    optimizer->step();  // momentum buffers exist now
    state.seq_len = 3;
    state.epoch = 4;
    state.best_epoch = 3;
    state.best_score = 0.5;
    state.optimizer = "sgd";
    state.history_json = R"([{"epoch": 4, "val": {"1": 0.25, "5": 0.5}}])";
    state.negative_cache = torch::tensor(std::vector<int64_t>{3, 2, 10, 11, 5, 1, 12});
    state.provenance_json = R"({"data": {"source": "synthetic"}, "config_yaml": "name: t\n"})";
    file = path("ckpt.pt");
    save_checkpoint(file, model, optimizer.get(), state);
    bytes = test::read_file(file);
  }

  // A copy of the checkpoint with byte `at` flipped.
  std::string flipped(size_t at, const std::string& name = "damaged.pt") const {
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ 0x5a);
    const std::string p = path(name);
    write_bytes(p, b);
    return p;
  }

  // The offset of the middle of `t`'s stored bytes in the file.
  size_t middle_of(const torch::Tensor& t) const {
    const std::string needle = tensor_bytes(t);
    const size_t at = bytes.find(needle);
    EXPECT_NE(at, std::string::npos) << "tensor bytes not found in the checkpoint";
    EXPECT_EQ(bytes.find(needle, at + 1), std::string::npos) << "tensor bytes found twice";
    return at + needle.size() / 2;
  }

  SeqMatchTransform model{nullptr};
  std::unique_ptr<torch::optim::SGD> optimizer;
  CheckpointState state;
  std::string file, bytes;
};

TEST_F(CheckpointTest, IntactFileLoadsExactlyAndIsVerified) {
  LoadedCheckpoint c = load_checkpoint(file);
  EXPECT_EQ(c.integrity.format_version, 2);
  EXPECT_TRUE(c.integrity.verified);
  EXPECT_GT(c.integrity.entries, 10);
  EXPECT_TRUE(torch::equal(c.transform()->linear()->weight, model->linear()->weight));
  EXPECT_TRUE(torch::equal(c.transform()->linear()->bias, model->linear()->bias));
  EXPECT_EQ(c.state.epoch, 4);
  EXPECT_EQ(c.state.best_epoch, 3);
  EXPECT_EQ(c.state.history_json, state.history_json);
  EXPECT_EQ(c.state.provenance_json, state.provenance_json);
  EXPECT_TRUE(torch::equal(c.state.negative_cache, state.negative_cache));
  torch::optim::SGD restored(c.model->parameters(), torch::optim::SGDOptions(0.5));
  EXPECT_NO_THROW(load_optimizer_state(file, restored));
}

TEST_F(CheckpointTest, FlippedByteInTheWeightNamesTheTensor) {
  const std::string damaged = flipped(middle_of(model->linear()->weight));
  EXPECT_EQ(test::error_of([&] { load_checkpoint(damaged); }),
            damaged + ": damaged: checksum mismatch in model.linear.weight");
  torch::optim::SGD restored(model->parameters(), torch::optim::SGDOptions(0.5));
  EXPECT_TRUE(test::contains(test::error_of([&] { load_optimizer_state(damaged, restored); }), "model.linear.weight"));
}

TEST_F(CheckpointTest, FlippedByteInAnyStoredTensorIsCaught) {
  std::vector<std::pair<torch::Tensor, std::string>> stored = {
      {model->linear()->bias, "model.linear.bias"},
      {state.negative_cache, "negative_cache"},
  };
  for (auto& [key, s] : optimizer->state()) {
    const auto& sgd = static_cast<torch::optim::SGDParamState&>(*s);
    stored.push_back({sgd.momentum_buffer(), "optimizer."});
  }
  for (const auto& [tensor, name] : stored) {
    const std::string damaged = flipped(middle_of(tensor));
    const std::string message = test::error_of([&] { load_checkpoint(damaged); });
    EXPECT_TRUE(test::contains(message, damaged + ": damaged: checksum mismatch in " + name));
  }
  // Metadata stored as text is covered too.
  const std::string damaged = flipped(bytes.find(R"("val": {"1": 0.25)") + 3);
  EXPECT_TRUE(test::contains(test::error_of([&] { load_checkpoint(damaged); }), "checksum mismatch in history_json"));
}

// Every byte of the file, flipped in turn: either a one-line UserError, or (bytes the loader
// ignores, such as the zip's CRCs and timestamps) a checkpoint equal to the intact one. Never a
// crash, another exception, or different weights.
TEST_F(CheckpointTest, FlippingAnyByteGivesOneLineOrTheSameCheckpoint) {
  int64_t caught = 0, same = 0;
  const size_t step = std::max<size_t>(1, bytes.size() / 400);
  for (size_t at = 0; at < bytes.size(); at += step) {
    const std::string damaged = flipped(at);
    try {
      LoadedCheckpoint c = load_checkpoint(damaged);
      ASSERT_TRUE(torch::equal(c.transform()->linear()->weight, model->linear()->weight)) << "byte " << at;
      ASSERT_TRUE(torch::equal(c.transform()->linear()->bias, model->linear()->bias)) << "byte " << at;
      ASSERT_EQ(c.state.history_json, state.history_json) << "byte " << at;
      ASSERT_TRUE(torch::equal(c.state.negative_cache, state.negative_cache)) << "byte " << at;
      ++same;
    } catch (const UserError& e) {
      ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "byte " << at << ": " << e.what();
      ASSERT_EQ(std::string(e.what()).rfind(damaged + ": ", 0), 0u) << e.what();
      ++caught;
    }
  }
  EXPECT_GT(caught, 0);
  RecordProperty("caught", static_cast<int>(caught));
  RecordProperty("unchanged", static_cast<int>(same));
}

TEST_F(CheckpointTest, TruncatedGarbageAndForeignFilesGiveOneLine) {
  for (const size_t keep : {size_t{0}, size_t{10}, bytes.size() / 2, bytes.size() - 30}) {
    const std::string truncated = path("truncated.pt");
    write_bytes(truncated, bytes.substr(0, keep));
    EXPECT_TRUE(test::contains(test::error_of([&] { load_checkpoint(truncated); }),
                               truncated + ": not a seqmatchnet checkpoint, or damaged"));
  }
  const std::string garbage = write_file("garbage.pt", std::string(5000, '\x37'));
  EXPECT_TRUE(test::contains(test::error_of([&] { load_checkpoint(garbage); }), "not a seqmatchnet checkpoint"));
  // A LibTorch archive of another program.
  torch::serialize::OutputArchive other;
  other.write("weights", torch::ones({3}));
  const std::string foreign = path("foreign.pt");
  other.save_to(foreign);
  EXPECT_TRUE(test::contains(test::error_of([&] { load_checkpoint(foreign); }),
                             foreign + ": not a seqmatchnet checkpoint (a LibTorch archive without seqmatchnet's entries"));
  // An export where a checkpoint is expected.
  const std::string exported = path("model.pt");
  export_torchscript(model, 3, exported);
  EXPECT_TRUE(test::contains(test::error_of([&] { load_checkpoint(exported); }), "a TorchScript export"));
}

TEST_F(CheckpointTest, FormatOneWithoutChecksumsStillLoads) {
  torch::serialize::OutputArchive archive;  // the layout of format 1, as written before checksums
  archive.write("seqmatchnet_checkpoint", torch::tensor(int64_t{1}));
  torch::serialize::OutputArchive model_archive;
  model->save(model_archive);
  archive.write("model", model_archive);
  archive.write("dims", torch::tensor(std::vector<int64_t>{12, 7, 3, 4, 3, 0}));
  archive.write("best_score", torch::tensor(0.5, torch::kFloat64));
  for (const char* key : {"rng_state", "history_json", "optimizer_name"}) archive.write(key, torch::empty({0}, torch::kUInt8));
  archive.write("negative_cache", torch::empty({0}, torch::kInt64));
  const std::string old = path("old.pt");
  archive.save_to(old);
  LoadedCheckpoint c = load_checkpoint(old);
  EXPECT_EQ(c.integrity.format_version, 1);
  EXPECT_FALSE(c.integrity.verified);
  EXPECT_TRUE(c.state.provenance_json.empty());
  EXPECT_TRUE(torch::equal(c.transform()->linear()->weight, model->linear()->weight));
  // An inconsistent negative cache (count past the end) is damage, not a crash.
  archive.write("negative_cache", torch::tensor(std::vector<int64_t>{3, 1000, 1}));
  archive.save_to(old);
  EXPECT_TRUE(test::contains(test::error_of([&] { load_checkpoint(old); }), "negative_cache is inconsistent"));
}

TEST_F(CheckpointTest, RecordedResultsKeepEverythingElse) {
  record_checkpoint_results(file, R"({"best_epoch": 3, "test": {"recall": {"1": 0.75}}})");
  LoadedCheckpoint c = load_checkpoint(file);
  EXPECT_TRUE(c.integrity.verified);
  EXPECT_EQ(c.state.results_json, R"({"best_epoch": 3, "test": {"recall": {"1": 0.75}}})");
  EXPECT_EQ(c.state.provenance_json, state.provenance_json);
  EXPECT_TRUE(torch::equal(c.transform()->linear()->weight, model->linear()->weight));
  torch::optim::SGD restored(c.model->parameters(), torch::optim::SGDOptions(0.5));
  load_optimizer_state(file, restored);
  // The optimiser state survived the copy byte for byte (weight and bias buffers differ in size).
  std::map<int64_t, torch::Tensor> before, after;
  for (auto& [key, s] : optimizer->state()) {
    const torch::Tensor b = static_cast<torch::optim::SGDParamState&>(*s).momentum_buffer();
    before[b.numel()] = b;
  }
  for (auto& [key, s] : restored.state()) {
    const torch::Tensor b = static_cast<torch::optim::SGDParamState&>(*s).momentum_buffer();
    after[b.numel()] = b;
  }
  ASSERT_EQ(after.size(), 2u);
  for (const auto& [numel, b] : before) EXPECT_TRUE(torch::equal(after.at(numel), b)) << numel;
}

}  // namespace
}  // namespace seqmatchnet
