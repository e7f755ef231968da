// Products in bfloat16: auto resolves by the CPU's flags (a function of the flags, tested on given
// sets); bf16 retrieval picks fp32's top-1 wherever the margin exceeds bf16's error and its
// distances stay within a stated tolerance; a bf16 training run's losses stay within a stated
// relative tolerance of fp32's, and its checkpoint is float32.

#include "seqmatchnet/runtime/precision.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/retriever.h"
#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace precision_test {

TEST(Precision, CpuFlagsAreReadAsWholeWords) {
  const CpuBf16Features zen4 = cpu_bf16_features_from("processor : 0\nflags\t\t: fpu avx512f avx512bw avx512_bf16 vaes\n");
  EXPECT_TRUE(zen4.avx512_bf16);
  EXPECT_FALSE(zen4.amx_bf16);
  EXPECT_EQ(zen4.flags(), "avx512_bf16");
  const CpuBf16Features spr = cpu_bf16_features_from("flags : avx512_bf16 amx_bf16 amx_tile amx_int8");
  EXPECT_TRUE(spr.amx_bf16);
  EXPECT_EQ(spr.flags(), "avx512_bf16 amx_bf16");
  const CpuBf16Features haswell = cpu_bf16_features_from("flags : fpu avx2 fma avx512_bf16x xamx_bf16");
  EXPECT_FALSE(haswell.native());
  EXPECT_EQ(haswell.flags(), "none");
  EXPECT_FALSE(cpu_bf16_features_from("").native());
  // Only the first processor's flags line is read.
  EXPECT_FALSE(cpu_bf16_features_from("flags : fpu\nbugs : avx512_bf16\n").native());
}

TEST(Precision, AutoIsBf16WhereTheHardwareHasItAndExplicitChoicesStay) {
  CpuBf16Features none, avx512, amx;
  avx512.avx512_bf16 = true;
  amx.amx_bf16 = true;
  EXPECT_EQ(resolve_precision(Precision::kAuto, torch::kCPU, none), Precision::kFp32);
  EXPECT_EQ(resolve_precision(Precision::kAuto, torch::kCPU, avx512), Precision::kBf16);
  EXPECT_EQ(resolve_precision(Precision::kAuto, torch::kCPU, amx), Precision::kBf16);
  EXPECT_EQ(resolve_precision(Precision::kAuto, torch::Device(torch::kCUDA, 0), none), Precision::kBf16);
  EXPECT_EQ(resolve_precision(Precision::kFp32, torch::kCPU, amx), Precision::kFp32);
  EXPECT_EQ(resolve_precision(Precision::kBf16, torch::kCPU, none), Precision::kBf16);
}

TEST(Precision, TheScopeSetsThisThreadsProductsAndRestoresThem) {
  EXPECT_EQ(product_precision(), Precision::kFp32);
  const torch::Tensor a = test::unit_rows(30, 64, 1), b = test::unit_rows(20, 64, 2);
  {
    const ProductPrecisionScope bf16(Precision::kBf16);
    EXPECT_EQ(product_precision(), Precision::kBf16);
    const torch::Tensor d = frame_distance_matrix(a, b);
    EXPECT_EQ(d.scalar_type(), torch::kFloat32);  // bf16 operands, float32 distances
    EXPECT_FALSE(torch::equal(d, [&] {
      const ProductPrecisionScope fp32(Precision::kFp32);
      return frame_distance_matrix(a, b);
    }()));
    EXPECT_EQ(product_precision(), Precision::kBf16);
  }
  EXPECT_EQ(product_precision(), Precision::kFp32);
}

// A route-like case: every query frame is a noisy view of its reference frame, sequences of 40.
struct NoisyRoute {
  torch::Tensor reference = test::unit_rows(400, 256, 11);
  torch::Tensor query = torch::nn::functional::normalize(
      reference + 0.08 * torch::randn({400, 256}, torch::TensorOptions().dtype(torch::kFloat32)),
      torch::nn::functional::NormalizeFuncOptions().dim(1));
  torch::Tensor bounds = test::bounds_of(std::vector<int64_t>(10, 40));
};

TEST(Precision, Bf16RetrievalPicksFp32sTop1WhereTheMarginExceedsItsErrorAndDistancesStayClose) {
  torch::manual_seed(3);
  const NoisyRoute route;
  // Single frames: squared distances 2 - 2 cos within 0.01 (a cosine rounded to bf16's 8 bits
  // moves by at most ~0.004, plus the operands' rounding).
  torch::Tensor fp32_frames, bf16_frames;
  {
    const ProductPrecisionScope s(Precision::kFp32);
    fp32_frames = frame_distance_matrix(route.reference, route.query);
  }
  {
    const ProductPrecisionScope s(Precision::kBf16);
    bf16_frames = frame_distance_matrix(route.reference, route.query);
  }
  EXPECT_LE((fp32_frames.square() - bf16_frames.square()).abs().max().item<double>(), 0.01);

  RetrieverOptions o;
  o.seq_len = 5;
  const EmbeddedTraversal reference{route.reference, route.bounds}, query{route.query, route.bounds};
  Retrieval fp32, bf16;
  {
    const ProductPrecisionScope s(Precision::kFp32);
    fp32 = make_retriever(o)->retrieve(reference, query, 2);
  }
  {
    const ProductPrecisionScope s(Precision::kBf16);
    bf16 = make_retriever(o)->retrieve(reference, query, 2);
  }
  // Sequence distances average L frame distances: within 0.01 of fp32's where both are finite.
  const torch::Tensor finite = torch::isfinite(fp32.distances.select(1, 0));
  EXPECT_LE((fp32.distances.select(1, 0) - bf16.distances.select(1, 0)).abs().masked_select(finite).max().item<double>(),
            0.01);
  int64_t compared = 0;
  for (int64_t j = 0; j < 400; ++j) {
    if (!finite[j].item<bool>()) continue;
    const double margin = fp32.distances[j][1].item<double>() - fp32.distances[j][0].item<double>();
    if (margin <= 0.02) continue;  // twice the stated error: a tie bf16 may break either way
    ++compared;
    EXPECT_EQ(bf16.indices[j][0].item<int64_t>(), fp32.indices[j][0].item<int64_t>()) << "query " << j;
  }
  EXPECT_GT(compared, 300);
}

class PrecisionTraining : public test::TempFolderTest {
 protected:
  PrecisionTraining() : TempFolderTest("precision_training_") {}
};

// The same simulated run in fp32 and in bf16: per-epoch losses within 5 % of each other, test
// Recall@1 within 0.03, and the bf16 run's checkpoint is float32 and loads like any other.
TEST_F(PrecisionTraining, Bf16LossesFollowFp32sAndTheCheckpointIsFloat32) {
  write_file("run.yaml", R"(name: precision
seed: 4
threads: 1
data:
  synthetic: {seed: 4, reference_frames: 1000, dim: 64}
  splits:
    train: {reference: [0, 700], query: [0, 700]}
    test: {reference: [700, 1000], query: [700, 990]}
  radius: {eval: 4, train_positive: 4, train_negative: 20}
train: {epochs: 3, lr: 0.001}
eval: {seq_len: 5, recall_at: [1, 5]}
)");
  for (const char* p : {"fp32", "bf16"}) {
    const test::RunResult r =
        test::run_seqmatchnet_in(dir(), std::string("train run.yaml --set train.precision=") + p + " --set eval.precision=" +
                                            p + " --out " + p);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(std::string("products in ") + p), std::string::npos) << r.output;
    // bf16 by name where it is emulated is kept, and said to be slow, once.
    size_t warnings = 0;
    for (size_t at = r.output.find("its products are emulated"); at != std::string::npos;
         at = r.output.find("its products are emulated", at + 1)) {
      ++warnings;
    }
    EXPECT_EQ(warnings, std::string(p) == "bf16" && !cpu_bf16_features().native() ? 1u : 0u) << r.output;
  }
  const nlohmann::json a = nlohmann::json::parse(test::read_file(path("fp32/metrics.json")));
  const nlohmann::json b = nlohmann::json::parse(test::read_file(path("bf16/metrics.json")));
  EXPECT_EQ(a["precision"], "fp32");
  EXPECT_EQ(b["precision"], "bf16");
  ASSERT_EQ(a["history"].size(), 3u);
  for (size_t e = 0; e < 3; ++e) {
    const double fa = a["history"][e]["loss"], fb = b["history"][e]["loss"];
    EXPECT_NEAR(fb, fa, 0.05 * fa) << "epoch " << e + 1;
  }
  EXPECT_NEAR(b["test"]["recall"]["1"].get<double>(), a["test"]["recall"]["1"].get<double>(), 0.03);
  LoadedCheckpoint best = load_checkpoint(path("bf16/checkpoints/best.pt"));
  ASSERT_TRUE(best.model);
  for (const torch::Tensor& p : best.model->parameters()) EXPECT_EQ(p.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(best.integrity.verified);

  const test::RunResult ev = test::run_seqmatchnet_in(
      dir(), "eval run.yaml --checkpoint bf16/checkpoints/best.pt --set eval.precision=fp32 --out ev");
  ASSERT_EQ(ev.exit_code, 0) << ev.output;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(path("ev/metrics.json")))["retrieval"]["precision"], "fp32");
  test::expect_user_error(test::run_seqmatchnet_in(dir(), "eval run.yaml --set eval.precision=fp16 --out ev2"),
                          {"eval.precision", "fp16"});
}

}  // namespace precision_test
}  // namespace seqmatchnet
