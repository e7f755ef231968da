// `bench` runs every step on small sizes and reports sane, complete rows (its timings are not
// asserted: speed belongs in the benchmark, not in tests).

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <unistd.h>

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/bench/benchmarks.h"
#include "seqmatchnet/bench/describe_bench.h"
#include "seqmatchnet/bench/shortlist_bench.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {
namespace {

TEST(Bench, RunsEveryStepOnSmallSizes) {
  BenchOptions o;
  o.n_ref = 300;
  o.n_query = 250;
  o.dim = 32;
  o.epoch_frames = 200;
  o.repeats = 1;
  o.online_map_frames = 500;
  const BenchReport report = run_benchmarks(o, torch::kCPU);
  EXPECT_GT(report.matmul_gflops, 0);
  EXPECT_GT(report.copy_gbytes, 0);
  std::vector<std::string> names;
  for (const BenchRow& r : report.rows) {
    names.push_back(r.name);
    EXPECT_GT(r.seconds, 0) << r.name;
    EXPECT_TRUE(std::isfinite(r.seconds)) << r.name;
  }
  ASSERT_EQ(names.size(), 11u);
  EXPECT_EQ(names.front(), "single-frame distance matrix");
  EXPECT_EQ(names[3], "sequence aggregation, 5 velocities + borders");
  EXPECT_NE(report.rows[3].note.find("x the v=1 shifted row (budget 6x)"), std::string::npos) << report.rows[3].note;
  EXPECT_EQ(names[8], "one training epoch (simulated route)");
  EXPECT_EQ(names.back(), "online localisation of one query frame");
  EXPECT_GE(report.sequence_peak_over_output, 1.0);  // at least its output (tests/match checks the bound)
  const std::string text = report.format();
  EXPECT_NE(text.find("GFLOP/s"), std::string::npos);
  EXPECT_NE(text.find("x floor"), std::string::npos);
}

TEST(Bench, PrecisionChoosesTheRowsProductsAndIsReported) {
  BenchOptions o;
  o.n_ref = 120;
  o.n_query = 100;
  o.dim = 16;
  o.epoch_frames = 150;
  o.repeats = 1;
  o.online_map_frames = 0;
  o.precision = Precision::kBf16;
  const BenchReport report = run_benchmarks(o, torch::kCPU);
  EXPECT_EQ(report.precision, "bf16");
  EXPECT_NE(report.format().find("rows' products in bf16"), std::string::npos) << report.format();
  EXPECT_EQ(report.rows.size(), 9u);  // the default rows without the online ones
  EXPECT_EQ(product_precision(), Precision::kFp32);  // the scope ended with the run
  o.precision = Precision::kAuto;
  o.epoch_frames = 0;
  EXPECT_EQ(run_benchmarks(o, torch::kCPU).precision, choice_name(resolve_precision(Precision::kAuto, torch::kCPU)));
}

TEST(Bench, ProductModeTimesOnlyTheMatrixProductOfTheGivenSize) {
  BenchOptions o;
  o.n_ref = 120;
  o.n_query = 90;
  o.dim = 16;
  o.repeats = 3;
  const BenchReport report = run_product_benchmark(o, torch::kCPU);
  // Both precisions, and LibTorch's own float32 product where oneDNN's replaces it (AVX-512 CPUs).
  ASSERT_EQ(report.rows.size(), onednn_fp32_matmul_preferred() ? 3u : 2u);
  EXPECT_EQ(report.rows[0].name, "matrix product [120, 16] x [16, 90] fp32");
  if (onednn_fp32_matmul_preferred()) {
    EXPECT_EQ(report.rows[2].name, "matrix product [120, 16] x [16, 90] fp32 (LibTorch)");
    EXPECT_NE(report.rows[0].note.find("oneDNN's AVX-512 matmul"), std::string::npos) << report.rows[0].note;
  } else {
    EXPECT_NE(report.rows[0].note.find("LibTorch's matmul"), std::string::npos) << report.rows[0].note;
  }
  // Where bf16 is emulated, it is timed on 1/8 of each side (the full size would take minutes).
  const bool native_bf16 = resolve_precision(Precision::kAuto, torch::kCPU) == Precision::kBf16;
  EXPECT_EQ(report.rows[1].name, native_bf16 ? "matrix product [120, 16] x [16, 90] bf16"
                                             : "matrix product [15, 16] x [16, 11] bf16 (emulated)");
  EXPECT_GT(report.rows[0].seconds, 0);
  EXPECT_GT(report.rows[1].seconds, 0);
  EXPECT_GT(report.matmul_gflops, 0);
  const std::string text = report.format();
  EXPECT_NE(text.find("median of 3"), std::string::npos) << text;
  EXPECT_NE(text.find("precision auto picks " + choice_name(resolve_precision(Precision::kAuto, torch::kCPU))),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("copy"), std::string::npos) << text;  // not measured in this mode
}

TEST(Bench, ShortlistModeReportsTimesMemoryAndRecall) {
  BenchOptions o;
  o.n_ref = 800;
  o.n_query = 300;
  o.dim = 32;
  o.shortlist.index = ShortlistIndex::kIvf;
  o.shortlist.k = 20;
  const ShortlistBenchReport r = run_shortlist_benchmark(o);
  EXPECT_EQ(r.n_query, 300);
  EXPECT_GT(r.stats.build_seconds, 0);
  EXPECT_GT(r.stats.search_seconds, 0);
  EXPECT_GT(r.stats.index_bytes, 800 * 32 * 4);  // vectors, ids and centroids
  EXPECT_EQ(r.stats.output_bytes, 300 * 20 * 12);
  EXPECT_GT(r.peak_after_mib, 0);
  EXPECT_GE(r.exhaustive_recall_at_1, 0);  // a 1 MB matrix: compared
  EXPECT_GT(r.recall_at_1, 0);
  const std::string text = r.format();
  EXPECT_NE(text.find("(N+M)K x 12 B"), std::string::npos) << text;
  EXPECT_NE(text.find("exhaustive"), std::string::npos) << text;
  o.shortlist.k = 0;
  EXPECT_THROW(run_shortlist_benchmark(o), UserError);
}

// bench --images: decode alone and with patchnorm (a model's rows need a TorchScript file, which
// the describe tests make with Python; here the two rows without one).
TEST(Bench, DescribeModeTimesDecodingAndPatchNormOfEveryImage) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("describe_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 20; ++i) cv::imwrite((dir / (std::to_string(i) + ".png")).string(), cv::Mat(32, 64, CV_8UC1, cv::Scalar(i * 10)));
  const DescribeBenchReport report = run_describe_benchmark(dir.string(), DescribeOptions{}, torch::kCPU, 2);
  ASSERT_EQ(report.rows.size(), 2u);
  EXPECT_EQ(report.rows[0].what, "decode only");
  EXPECT_EQ(report.rows[1].what, "decode + patchnorm 64x32, patches of 8");
  for (const DescribeBenchRow& r : report.rows) {
    EXPECT_EQ(r.images, 20) << r.what;
    EXPECT_GT(r.images_per_second(), 0) << r.what;
  }
  EXPECT_NE(report.format().find("images/s"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Bench, RejectsBadSizes) {
  BenchOptions o;
  o.n_ref = 3;
  EXPECT_THROW(run_benchmarks(o, torch::kCPU), UserError);
}

}  // namespace
}  // namespace seqmatchnet
