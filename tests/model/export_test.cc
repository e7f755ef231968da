// A TorchScript export reloads (C++ torch::jit::load, and Python torch.jit.load when Debian's
// python3-torch is installed) and gives the same outputs as the model it came from.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cstdlib>
#include <fstream>
#include <unistd.h>
#include <filesystem>

#include "seqmatchnet/data/matrix_io.h"
#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/export.h"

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
    export_torchscript(model, /*seq_len=*/4, path);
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
};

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

TEST_F(ExportFixture, ReloadsInPython) {
  if (std::system("/usr/bin/python3 -c 'import torch, numpy' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "Debian's python3-torch / python3-numpy are not installed (scripts/install-deps.sh installs them)";
  }
  const torch::NoGradGuard no_grad;
  write_matrix((dir / "ref.npy").string(), to_float_matrix(reference));
  write_matrix((dir / "query.npy").string(), to_float_matrix(query));
  write_matrix((dir / "embed.npy").string(), to_float_matrix(model->forward(reference)));
  write_matrix((dir / "match.npy").string(), to_float_matrix(expected_match()));
  const std::string cmd = "/usr/bin/python3 " SEQMATCHNET_SOURCE_DIR "/tests/python/check_export.py " + path + " " +
                          (dir / "ref.npy").string() + " " + (dir / "query.npy").string() + " " +
                          (dir / "embed.npy").string() + " " + (dir / "match.npy").string() + " 4";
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
