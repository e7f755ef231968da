// `bench` runs every step on small sizes and reports sane, complete rows (its timings are not
// asserted: speed belongs in the benchmark, not in tests).

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "seqmatchnet/bench/benchmarks.h"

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
  ASSERT_EQ(names.size(), 10u);
  EXPECT_EQ(names.front(), "single-frame distance matrix");
  EXPECT_EQ(names[7], "one training epoch (simulated route)");
  EXPECT_EQ(names.back(), "online localisation of one query frame");
  EXPECT_GE(report.sequence_peak_over_output, 1.0);  // at least its output (tests/match checks the bound)
  const std::string text = report.format();
  EXPECT_NE(text.find("GFLOP/s"), std::string::npos);
  EXPECT_NE(text.find("x floor"), std::string::npos);
}

TEST(Bench, RejectsBadSizes) {
  BenchOptions o;
  o.n_ref = 3;
  EXPECT_THROW(run_benchmarks(o, torch::kCPU), UserError);
}

}  // namespace
}  // namespace seqmatchnet
