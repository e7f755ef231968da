// The paper's suites in release mode (no --synthetic): the datasets come from the authors'
// release layout under --release-root. The real struct files of ../shared (skipped without
// them), small random descriptors standing in for the NetVLAD files, which ../shared lacks.
// What a user with the descriptors gets: every cell whose data are in the release runs (raw and
// trained rows), and every cell that needs Brisbane, which the release does not have, is listed
// with that reason instead of a number.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>
#include <utility>

#include "seqmatchnet/reproduce/runner.h"
#include "seqmatchnet/reproduce/suite.h"
#include "tests/support/release_data.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;

class ReproduceRelease : public test::TempFolderTest {
 protected:
  ReproduceRelease() : TempFolderTest("reproduce_release_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    SKIP_WITHOUT_RELEASE();
    fs::create_directories(dir() / "release/descData/netvlad-pytorch");
    fs::create_directory_symlink(fs::absolute(test::release_root() + "/structFiles"), dir() / "release/structFiles");
    // Oxford v1.0's two traversals, with the row counts of its names files; 8-D.
    write_descriptors("oxford_2015-03-17-11-08-44_stereo_left.npy", 4599);
    write_descriptors("oxford_2014-12-16-18-44-24_stereo_left.npy", 4550);
  }

  void write_descriptors(const std::string& name, int64_t rows) {
    test::write_random_descriptors((dir() / "release/descData/netvlad-pytorch" / name).string(), rows);
  }

  ReproduceReport run(const std::string& table) {
    const Suite suite = load_suite(std::string(SEQMATCHNET_SOURCE_DIR) + "/configs/paper/" + table + ".yaml");
    ReproduceOptions o;
    o.out = path(table);
    o.release_root = path("release");
    o.overrides = {"train.epochs=1"};
    return run_suite(suite, o);
  }
};

TEST_F(ReproduceRelease, Table3RunsOxfordsRawRowsAndNamesBrisbaneWhereItIsNeeded) {
  torch::set_num_threads(2);
  const ReproduceReport report = run("table3");
  int done = 0;
  for (const CellResult& c : report.cells) {
    SCOPED_TRACE(c.row + " / " + c.column);
    // Raw rows on Oxford run on the release; everything trained here trains on the other city.
    const bool raw = contains(c.row, "NetVLAD") || contains(c.row, "Smoothing") || contains(c.row, "Delta");
    if (c.column == "Oxford" && raw) {
      EXPECT_TRUE(c.done) << c.reason;
      EXPECT_FALSE(c.stand_in);
      EXPECT_EQ(c.test_data, "authors' release: oxford-v1.0");
      EXPECT_EQ(c.recall.size(), 100u);
      ++done;
    } else {
      EXPECT_FALSE(c.done);
      EXPECT_TRUE(contains(c.reason, "Brisbane is not in the authors' data release")) << c.reason;
    }
  }
  EXPECT_EQ(done, 4);
}

// Cross-city on the release: the Oxford and MSLS-Melbourne rows train on the release's data
// (one run each) and test on every released city.
TEST_F(ReproduceRelease, Table2TrainsOnReleasedCitiesAndTestsOnEveryReleasedCity) {
  torch::set_num_threads(2);
  for (const auto& [city, rows] : {std::pair<std::string, std::pair<int64_t, int64_t>>{"amman", {953, 835}},
                                   {"melbourne", {4973, 4474}}}) {
    write_descriptors("msls_" + city + "_database.npy", rows.first);
    write_descriptors("msls_" + city + "_query.npy", rows.second);
  }
  const ReproduceReport report = run("table2");
  int trained = 0;
  for (const CellResult& c : report.cells) {
    SCOPED_TRACE(c.row + " / " + c.column);
    if (c.row == "Brisbane" || c.column == "Brisbane") {
      EXPECT_FALSE(c.done);
      EXPECT_TRUE(contains(c.reason, "Brisbane is not in the authors' data release")) << c.reason;
      continue;
    }
    EXPECT_TRUE(c.done) << c.reason;
    EXPECT_FALSE(c.stand_in);
    EXPECT_TRUE(contains(c.test_data, "authors' release")) << c.test_data;
    if (c.row == "Oxford") {
      EXPECT_EQ(c.train_data, "authors' release: oxford-v1.0");
    } else if (c.row == "MSLS-Melbourne") {
      EXPECT_EQ(c.train_data, "authors' release: msls-melbourne");
    }
    trained += !c.train_data.empty();
  }
  EXPECT_EQ(trained, 4);  // {Oxford, MSLS-Melbourne} x {Oxford, MSLS-Amman}
  EXPECT_EQ(std::distance(fs::directory_iterator(dir() / "table2" / "train"), fs::directory_iterator()), 2);
}

}  // namespace
}  // namespace seqmatchnet
