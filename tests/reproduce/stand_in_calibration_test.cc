// The stand-ins are as hard as the paper's data: configs/paper/calibration.yaml run with
// --synthetic (every raw row: single frame, sequence matching at L = 5, 10, 20, Smoothing and
// Delta) lands within 0.05 Recall@1 of each published raw value, on the stand-ins' fixed seeds.
// This is what README "How hard the stand-ins are" reports; a change to the simulator or to
// the stand-in files that moves a stand-in off its calibration fails here.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <set>
#include <string>

#include "seqmatchnet/reproduce/runner.h"
#include "seqmatchnet/reproduce/suite.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

class StandInCalibration : public test::TempFolderTest {
 protected:
  StandInCalibration() : TempFolderTest("calibration_") {}
};

TEST_F(StandInCalibration, RawRecallAt1IsWithinFiveHundredthsOfEveryPublishedRawRow) {
  torch::set_num_threads(2);
  const Suite suite = load_suite(std::string(SEQMATCHNET_SOURCE_DIR) + "/configs/paper/calibration.yaml");
  ReproduceOptions o;
  o.synthetic = true;
  o.out = path("out");
  const ReproduceReport report = run_suite(suite, o);

  std::set<std::string> compared;
  for (const CellResult& c : report.cells) {
    ASSERT_TRUE(c.done) << c.row << " / " << c.column << ": " << c.reason;
    const SuiteRow* row = nullptr;
    for (const SuiteRow& r : suite.rows)
      if (r.name == c.row) row = &r;
    ASSERT_NE(row, nullptr) << c.row;
    const auto published = row->published.find(c.column);
    if (published == row->published.end()) continue;  // no raw row in the paper (Nordland, Melbourne)
    EXPECT_TRUE(c.stand_in) << c.row << " / " << c.column;
    const double ours = c.recall.at(0);
    const double paper = published->second[0];
    RecordProperty(c.row + " / " + c.column, std::to_string(ours));
    EXPECT_LE(std::abs(ours - paper), 0.05) << c.row << " / " << c.column << ": stand-in Recall@1 " << ours
                                            << ", paper " << paper;
    compared.insert(c.row + " / " + c.column);
  }
  // Oxford and Brisbane at L = 1, 5, 10, 20 with Smoothing and Delta, and MSLS-Amman at L = 5:
  // the test cannot pass by comparing nothing.
  EXPECT_EQ(compared.size(), 13u);
  EXPECT_TRUE(compared.count("Sequence matching, L = 20 / Brisbane"));
  EXPECT_TRUE(compared.count("Sequence matching, L = 5 / MSLS-Amman"));
}

}  // namespace
}  // namespace seqmatchnet
