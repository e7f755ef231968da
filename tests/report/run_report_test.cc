// report.html of run folders written by older builds or edited by hand: keys they lack read as
// "-", values of another type are one clear error naming metrics.json, never a crash.

#include "seqmatchnet/report/run_report.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

class RunReport : public test::TempFolderTest {
 protected:
  RunReport() : TempFolderTest("run_report_") {}
};

TEST_F(RunReport, AnOlderTrainRunWithoutSomeKeysStillGetsItsPage) {
  // No "skipped", "lr" or "seconds" per epoch, no precision_recall, no provenance.json.
  write_file("metrics.json", R"({"history": [{"epoch": 1, "loss": 0.25, "triplets": 10, "val": {"1": 0.5, "5": 0.75}}],
    "best": {"epoch": 1}, "test": {"split": "test", "seq_len": 5, "radius": 2, "num_queries": 10,
    "recall": {"1": 0.625, "5": 0.875}}, "raw_baseline": {}})");
  write_file("config.yaml", "name: old\n");
  const std::string page = report::run_report_html(dir().string());
  EXPECT_NE(page.find("<title>old: train</title>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"num\">0.625</td>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"num\">0.2500</td>"), std::string::npos);  // the epoch's loss
  EXPECT_NE(page.find("<td>-</td>"), std::string::npos);                       // what it lacks
}

TEST_F(RunReport, ValuesOfAnotherTypeAreOneLineNamingTheFile) {
  write_file("metrics.json", R"({"recall": {"1": "high"}, "seq_len": "five", "num_queries": "many"})");
  const std::string message = test::error_of([&] { report::run_report_html(dir().string()); });
  EXPECT_EQ(message.rfind(path("metrics.json") + ": not the metrics this build writes (", 0), 0u) << message;
  write_file("metrics.json", R"({"nothing": 1})");
  EXPECT_EQ(test::error_of([&] { report::run_report_html(dir().string()); }),
            path("metrics.json") + ": not the metrics of a train, eval or figures run (expected history, recall or "
                                   "distance_profile)");
}

}  // namespace
}  // namespace seqmatchnet
