// A TorchScript export reloads (C++ torch::jit::load, and Python torch.jit.load when Debian's
// python3-torch is installed) and gives the same outputs as the model it came from; it carries
// its provenance and checksums, verify() holds on the intact file, and a damaged one is refused.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cstdlib>
#include <fstream>
#include <unistd.h>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/provenance/build_info.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

struct ExportFixture : ::testing::Test {
  void SetUp() override {
    dir = fs::temp_directory_path() / ("seqmatchnet_export_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    torch::manual_seed(11);
    model = SeqMatchTransform(12, 7);  // random init, out_dim != D
    reference = torch::randn({20, 12});
    query = torch::randn({16, 12});
    path = (dir / "model.pt").string();
    provenance.training_config = "name: exported\ntrain:\n  epochs: 3\n";
    provenance.training_data = {{"/data/ref.npy", std::string(64, 'a')}, {"/data/qry.npy", std::string(64, 'b')}};
    provenance.val_recall = {{1, 0.5}, {5, 0.75}};
    provenance.test_recall = {{1, 0.25}};
    provenance.best_epoch = 3;
    provenance.provenance_json = R"({"run": {"data": {"source": "files"}}})";
    export_torchscript(model, /*seq_len=*/4, path, provenance);
  }
  void TearDown() override { fs::remove_all(dir); }

  torch::Tensor expected_match() {
    const torch::NoGradGuard no_grad;
    const auto one = [](int64_t n) { return torch::tensor({int64_t{0}, n}).repeat({n, 1}); };
    return sequence_distance_matrix(model->forward(reference), model->forward(query), window_starts(one(20), 4),
                                    window_starts(one(16), 4), 4);
  }

  fs::path dir;
  SeqMatchTransform model{nullptr};
  torch::Tensor reference, query;
  std::string path;
  ExportProvenance provenance;
};

std::string raw_bytes(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  return std::string(static_cast<const char*>(c.data_ptr()), static_cast<size_t>(c.numel()) * c.element_size());
}

TEST_F(ExportFixture, ReloadsInCppWithSameForwardAndMatch) {
  torch::jit::Module loaded = torch::jit::load(path);
  const torch::NoGradGuard no_grad;
  const torch::Tensor y = loaded.forward({reference}).toTensor();
  EXPECT_TRUE(torch::allclose(y, model->forward(reference), 1e-5, 1e-6));
  EXPECT_NEAR(y.norm(2, -1).mean().item<double>(), 1.0, 1e-5);
  const torch::Tensor batched = loaded.forward({reference.view({4, 5, 12})}).toTensor();
  EXPECT_TRUE(torch::allclose(batched.view({20, 7}), y, 1e-5, 1e-6));
  EXPECT_EQ(loaded.attr("seq_len").toInt(), 4);
  EXPECT_EQ(loaded.attr("in_dim").toInt(), 12);
  EXPECT_EQ(loaded.attr("out_dim").toInt(), 7);
  const torch::Tensor m = loaded.get_method("match")({reference, query}).toTensor();
  EXPECT_TRUE(torch::allclose(m, expected_match(), 1e-5, 1e-6));

  const TorchScriptTransform wrapped(path);
  EXPECT_EQ(wrapped.seq_len(), 4);
  EXPECT_TRUE(torch::allclose(wrapped.embed(reference), y, 1e-5, 1e-6));
}

TEST_F(ExportFixture, MatchRejectsTooFewFrames) {
  torch::jit::Module loaded = torch::jit::load(path);
  try {
    loaded.get_method("match")({reference.slice(0, 0, 3), query});
    FAIL() << "match() accepted 3 reference frames with seq_len 4";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("at least seq_len frames"), std::string::npos) << e.what();
  }
}

TEST_F(ExportFixture, CarriesProvenanceAndChecksums) {
  torch::jit::Module loaded = torch::jit::load(path);
  EXPECT_TRUE(loaded.run_method("verify").toBool());
  EXPECT_EQ(loaded.attr("checksum").toStringRef(), loaded.run_method("compute_checksum").toStringRef());
  EXPECT_EQ(loaded.attr("seqmatchnet_version").toStringRef(), build_info().version);
  EXPECT_EQ(loaded.attr("training_config").toStringRef(), provenance.training_config);
  EXPECT_EQ(loaded.attr("best_epoch").toInt(), 3);
  const auto digests = loaded.attr("parameter_sha256").toGenericDict();
  EXPECT_EQ(digests.at("weight").toStringRef(), sha256_hex(raw_bytes(model->linear()->weight)));
  const nlohmann::json text = nlohmann::json::parse(loaded.attr("provenance").toStringRef());
  EXPECT_EQ(text["training"]["run"]["data"]["source"], "files");
  EXPECT_EQ(text["val_recall"]["5"], 0.75);
  EXPECT_EQ(sha256_hex(loaded.attr("provenance").toStringRef()), loaded.attr("metadata_sha256").toStringRef());

  const TorchScriptTransform wrapped(path);
  const ExportMetadata& md = wrapped.metadata();
  EXPECT_TRUE(md.verified);
  EXPECT_EQ(md.out_dim, 7);
  EXPECT_EQ(md.provenance.training_data, provenance.training_data);
  EXPECT_EQ(md.provenance.val_recall, provenance.val_recall);
  EXPECT_EQ(md.provenance.test_recall, provenance.test_recall);

  // verify() recomputes from the parameters: a changed weight is seen at once.
  const torch::NoGradGuard no_grad;
  loaded.attr("weight").toTensor()[2][3] += 1e-6f;
  EXPECT_FALSE(loaded.run_method("verify").toBool());
}

TEST_F(ExportFixture, FlippedByteInTheWeightIsRefused) {
  std::string bytes = test::read_file(path);
  const std::string needle = raw_bytes(model->linear()->weight);
  const size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos);
  bytes[at + needle.size() / 2] ^= 0x10;
  const std::string damaged = (dir / "damaged.pt").string();
  std::ofstream(damaged, std::ios::binary) << bytes;
  EXPECT_FALSE(torch::jit::load(damaged).run_method("verify").toBool());
  EXPECT_EQ(test::error_of([&] { TorchScriptTransform{damaged}; }), damaged + ": damaged: checksum mismatch in weight");
}

// Flipping bytes across the file: a one-line UserError, or an export that embeds exactly as
// the intact one.
TEST_F(ExportFixture, FlippingAnyByteGivesOneLineOrTheSameModel) {
  const std::string bytes = test::read_file(path);
  const torch::Tensor expected = TorchScriptTransform(path).embed(reference);
  const std::string damaged = (dir / "damaged.pt").string();
  int64_t caught = 0;
  const size_t step = std::max<size_t>(1, bytes.size() / 150);
  for (size_t at = step / 2; at < bytes.size(); at += step) {
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ 0x5a);
    std::ofstream(damaged, std::ios::binary | std::ios::trunc) << b;
    try {
      const TorchScriptTransform t(damaged);
      ASSERT_TRUE(torch::equal(t.embed(reference), expected)) << "byte " << at;
    } catch (const UserError& e) {
      ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "byte " << at << ": " << e.what();
      ++caught;
    }
  }
  EXPECT_GT(caught, 0);
}

TEST_F(ExportFixture, ReloadsInPython) {
  if (std::system("/usr/bin/python3 -c 'import torch, numpy' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "Debian's python3-torch / python3-numpy are not installed (scripts/install-deps.sh installs them)";
  }
  const torch::NoGradGuard no_grad;
  write_matrix((dir / "ref.npy").string(), to_float_matrix(reference));
  write_matrix((dir / "query.npy").string(), to_float_matrix(query));
  write_matrix((dir / "embed.npy").string(), to_float_matrix(model->forward(reference)));
  write_matrix((dir / "match.npy").string(), to_float_matrix(expected_match()));
  const nlohmann::json expected = {{"seqmatchnet_version", build_info().version},
                                   {"training_config", provenance.training_config},
                                   {"training_data", provenance.training_data},
                                   {"val_recall", {{"1", 0.5}, {"5", 0.75}}},
                                   {"test_recall", {{"1", 0.25}}},
                                   {"best_epoch", 3}};
  std::ofstream((dir / "expected.json").string()) << expected.dump();
  const std::string cmd = "/usr/bin/python3 " SEQMATCHNET_SOURCE_DIR "/tests/python/check_export.py " + path + " " +
                          (dir / "ref.npy").string() + " " + (dir / "query.npy").string() + " " +
                          (dir / "embed.npy").string() + " " + (dir / "match.npy").string() + " 4 " +
                          (dir / "expected.json").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(TorchScriptTransform, RejectsMissingAndForeignFiles) {
  EXPECT_THROW(TorchScriptTransform("/nonexistent/model.pt"), UserError);
  const std::string junk = (fs::temp_directory_path() / "seqmatchnet_junk.pt").string();
  { std::ofstream(junk) << "not a model"; }
  EXPECT_THROW(TorchScriptTransform{junk}, UserError);
  fs::remove(junk);
}

}  // namespace
}  // namespace seqmatchnet
