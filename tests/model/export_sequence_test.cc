// Sequence-descriptor exports (model/export_sequence.h): reloaded in C++ and in Python
// (Debian's python3-torch) they give the C++ model's descriptors; a SeqNet's state_dict is the
// release's nn.Conv1d's.

#include "seqmatchnet/model/export_sequence.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <cstdlib>
#include <filesystem>

#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/traversal.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

class SequenceExport : public test::TempFolderTest {
 protected:
  SequenceExport() : TempFolderTest("seqmatchnet_sequence_export_") {}

  // Exports `model`, reloads it with torch::jit::load and checks forward on windows of `length`
  // frames against the C++ model; then, when Python's torch is there, the same in Python.
  void check_round_trip(SequenceDescriptor model, int64_t length) {
    const torch::NoGradGuard no_grad;
    const std::string file = path(choice_name(model->kind()) + ".pt");
    export_sequence_torchscript(model, file);
    const torch::Tensor windows = torch::randn({6, length, model->in_dim()});
    const torch::Tensor expected = model->forward(windows);
    torch::jit::Module loaded = torch::jit::load(file);
    const torch::Tensor got = loaded.forward({windows}).toTensor();
    EXPECT_TRUE(torch::allclose(got, expected, 1e-5, 1e-6)) << choice_name(model->kind());
    EXPECT_EQ(loaded.attr("kind").toStringRef(), choice_name(model->kind()));
    EXPECT_EQ(loaded.attr("seq_len").toInt(), model->seq_len());
    EXPECT_TRUE(loaded.run_method("verify").toBool());
    if (std::system("/usr/bin/python3 -c 'import torch, numpy' >/dev/null 2>&1") != 0) {
      python_skipped = true;
      return;
    }
    write_matrix(path("windows.npy"), to_float_matrix(windows.reshape({-1, model->in_dim()})));
    write_matrix(path("expected.npy"), to_float_matrix(expected));
    const std::string cmd = "/usr/bin/python3 " SEQMATCHNET_SOURCE_DIR "/tests/python/check_sequence_export.py " +
                            file + " " + path("windows.npy") + " " + std::to_string(length) + " " +
                            path("expected.npy") + " " + choice_name(model->kind()) + " " +
                            std::to_string(model->seq_len());
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }

  bool python_skipped = false;
};

TEST_F(SequenceExport, SmoothingAndDeltaReloadInCppAndPython) {
  torch::manual_seed(1);
  check_round_trip(SequenceDescriptor(ModelKind::kSmoothing, 8, 0, 1, 5), 5);
  check_round_trip(SequenceDescriptor(ModelKind::kDelta, 8, 0, 1, 5), 5);
  check_round_trip(SequenceDescriptor(ModelKind::kDelta, 8, 0, 1, 4), 4);
  if (python_skipped) GTEST_SKIP() << "Debian's python3-torch / python3-numpy are not installed (C++ reload checked)";
}

TEST_F(SequenceExport, SeqNetReloadsWithTheReleasesConv1dStateDict) {
  torch::manual_seed(2);
  SequenceDescriptor s5(ModelKind::kSeqNet, 8, 6, 3, 5);  // random init, out_dim != D
  check_round_trip(s5, 5);
  check_round_trip(s5, 10);  // trained at one L, used at another, as the release does on Nordland
  torch::jit::Module loaded = torch::jit::load(path("seqnet.pt"));
  const auto params = loaded.named_parameters();
  std::vector<std::string> names;
  for (const auto& p : params) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"conv.weight", "conv.bias"}));
  SequenceDescriptor s1(ModelKind::kSeqNet, 8, 8, 1, 1);
  check_round_trip(s1, 1);
  if (python_skipped) GTEST_SKIP() << "Debian's python3-torch / python3-numpy are not installed (C++ reload checked)";
}

}  // namespace
}  // namespace seqmatchnet
