// data.source: seqnet-release end to end on the real struct files, with small random
// descriptors standing in for the authors' NetVLAD files (not shipped with ../shared).

#include "seqmatchnet/data/release/release_dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/data/io/npy.h"
#include "tests/support/release_data.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace release_dataset_test {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

class ReleaseDataset : public test::TempFolderTest {
 protected:
  ReleaseDataset() : TempFolderTest("seqmatchnet_release_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    if (!test::have_release()) GTEST_SKIP() << "the authors' release struct files are not beside the checkout ("
                                            << test::release_root() << "/structFiles)";
    fs::create_directories(dir() / "descData/netvlad-pytorch");
    fs::create_directory_symlink(fs::absolute(test::release_root() + "/structFiles"), dir() / "structFiles");
  }

  // Writes ROOT/descData/netvlad-pytorch/<name>: `rows` random 8-D float32 descriptors.
  void write_descriptors(const std::string& name, int64_t rows) {
    test::write_random_descriptors((dir() / "descData/netvlad-pytorch" / name).string(), rows);
  }

  DataOptions options(const std::string& dataset) const {
    DataOptions o;
    o.source = DataSource::kSeqnetRelease;
    o.seqnet_release.root = dir().string();
    o.seqnet_release.dataset = dataset;
    return o;
  }

  void write_oxford() {
    write_descriptors("oxford_2015-03-17-11-08-44_stereo_left.npy", 4599);
    write_descriptors("oxford_2014-12-16-18-44-24_stereo_left.npy", 4550);
  }
};

double position(const Traversal& t, int64_t frame, int64_t dim = 0) { return t.positions[frame][dim].item<double>(); }

TEST_F(ReleaseDataset, NordlandSplitsRadiiAndPositions) {
  write_descriptors("nordland-clean-summer.npy", 27592);
  write_descriptors("nordland-clean-winter.npy", 27592);
  const Dataset data = load_dataset(options("nordland-sw"));
  const DataOptions& o = data.options;
  EXPECT_EQ(data.reference.size(), 27592);
  EXPECT_EQ(data.query.size(), 27592);
  EXPECT_EQ(data.reference.dim(), 8);
  EXPECT_EQ(o.splits.train.reference, (std::vector<int64_t>{0, 15000}));
  EXPECT_EQ(o.splits.train.query, (std::vector<int64_t>{0, 15000}));
  EXPECT_EQ(o.splits.test.reference, (std::vector<int64_t>{15100, 18100}));
  EXPECT_EQ(o.splits.val.query, (std::vector<int64_t>{18200, 21200}));
  EXPECT_DOUBLE_EQ(o.radius.eval, 10);
  EXPECT_DOUBLE_EQ(o.radius.train_positive, 10);
  EXPECT_DOUBLE_EQ(o.radius.train_negative, 40);
  EXPECT_EQ(position(data.reference, 0), 0);
  EXPECT_EQ(position(data.query, 15100), 15100);
  EXPECT_EQ(position(data.query, 21199), 21199);
  EXPECT_TRUE(std::isnan(position(data.reference, 15050)));  // between splits: the release gives no position
  const SplitData test = *select_split(data, SplitName::kTest, false, 5);
  EXPECT_EQ(test.reference.size(), 3000);
  EXPECT_EQ(position(test.query, 0), 15100);
}

TEST_F(ReleaseDataset, OxfordTrainIsTwoRangesWithABoundAtTheGap) {
  write_oxford();
  const Dataset data = load_dataset(options("oxford-v1.0"));
  const DataOptions& o = data.options;
  EXPECT_EQ(data.reference.size(), 4599);
  EXPECT_EQ(data.query.size(), 4550);
  ASSERT_EQ(o.splits.train.reference.size(), 4u);  // two ranges
  ASSERT_EQ(o.splits.train.query.size(), 4u);
  EXPECT_EQ(o.splits.train.reference.front(), 0);
  EXPECT_EQ(o.splits.train.reference.back(), 4599);
  EXPECT_EQ(o.splits.test.reference, (std::vector<int64_t>{2410, 3984}));
  EXPECT_EQ(o.splits.val.query, (std::vector<int64_t>{2361, 3937}));
  EXPECT_DOUBLE_EQ(o.radius.eval, 10);
  EXPECT_DOUBLE_EQ(o.radius.train_positive, 5);
  EXPECT_DOUBLE_EQ(o.radius.train_negative, 20);

  const SplitData train = *select_split(data, SplitName::kTrain, false, 5);
  EXPECT_EQ(train.reference.size(), 2981);
  EXPECT_EQ(train.query.size(), 2931);
  const int64_t gap = o.splits.train.reference[1];  // frames of the first range
  EXPECT_EQ(train.reference.seq_bounds[gap - 1][1].item<int64_t>(), gap);
  EXPECT_EQ(train.reference.seq_bounds[gap][0].item<int64_t>(), gap);
  // The first frame after the gap is the frame the second range starts at.
  EXPECT_EQ(position(train.reference, gap), position(data.reference, o.splits.train.reference[2]));
  EXPECT_NEAR(position(train.reference, 0, 0), 5735845.50, 0.01);  // northing
  EXPECT_NEAR(position(train.reference, 0, 1), 619994.97, 0.01);   // easting
}

TEST_F(ReleaseDataset, EvalRadiusOverridesThePapers) {
  write_oxford();
  DataOptions o = options("oxford-pnv");
  o.seqnet_release.eval_radius = 25;
  const DataOptions resolved = load_dataset(o).options;
  EXPECT_DOUBLE_EQ(resolved.radius.eval, 25);
  EXPECT_EQ(resolved.splits.test.reference.size(), 22u);  // 11 ranges
  EXPECT_TRUE(o.splits.test.reference.empty());  // the input is not changed
}

TEST_F(ReleaseDataset, MslsWholeCityWithSequenceBounds) {
  write_descriptors("msls_amman_database.npy", 953);
  write_descriptors("msls_amman_query.npy", 835);
  const Dataset data = load_dataset(options("msls-amman"));
  const DataOptions& o = data.options;
  EXPECT_EQ(o.splits.train.reference, (std::vector<int64_t>{0, 953}));
  EXPECT_EQ(o.splits.test.query, (std::vector<int64_t>{0, 835}));
  EXPECT_DOUBLE_EQ(o.radius.eval, 20);
  EXPECT_DOUBLE_EQ(o.radius.train_positive, 10);
  EXPECT_DOUBLE_EQ(o.radius.train_negative, 10);
  // The first database sequence is frames [0, 10) (seqBounds "0 10": end exclusive).
  EXPECT_EQ(data.reference.seq_bounds[9][1].item<int64_t>(), 10);
  EXPECT_EQ(data.reference.seq_bounds[10][0].item<int64_t>(), 10);
  EXPECT_NEAR(position(data.reference, 0, 0), 767652.88, 0.01);
}

TEST_F(ReleaseDataset, ResolvedConfigReloadsToTheSameSplits) {
  write_oxford();
  ExperimentOptions e;
  e.data = load_dataset(options("oxford-v1.0")).options;
  const std::string yaml = write_file("config.yaml", resolved_config_yaml(e));
  ExperimentOptions again = load_experiment(yaml, {});
  const SplitsOptions before = again.data.splits;
  EXPECT_EQ(before.train.reference, e.data.splits.train.reference);
  const DataOptions reloaded = load_dataset(again.data).options;
  EXPECT_EQ(reloaded.splits.train.query, e.data.splits.train.query);
  EXPECT_DOUBLE_EQ(reloaded.radius.train_positive, 5);
}

TEST_F(ReleaseDataset, MissingDescriptorFileSaysWhereToGetIt) {
  DataOptions o = options("nordland-sw");
  const std::string e = error_of([&] { load_dataset(o); });
  EXPECT_TRUE(contains(e, (dir() / "descData/netvlad-pytorch/nordland-clean-summer.npy").string() + ": file not found"));
  EXPECT_TRUE(contains(e, "https://github.com/oravus/seqNet"));
  EXPECT_TRUE(contains(e, "put them under " + (dir() / "descData/netvlad-pytorch").string() + "/"));
  DataOptions m = options("msls-austin");
  EXPECT_TRUE(contains(error_of([&] { load_dataset(m); }), "https://github.com/oravus/SeqMatchNet"));
}

TEST_F(ReleaseDataset, DescriptorRowsMustMatchTheNamesFile) {
  write_descriptors("nordland-clean-summer.npy", 27592);
  write_descriptors("nordland-clean-winter.npy", 100);
  DataOptions o = options("nordland-sw");
  const std::string e = error_of([&] { load_dataset(o); });
  EXPECT_TRUE(contains(e, "nordland-clean-winter.npy: 100 rows, expected 27592"));
  EXPECT_TRUE(contains(e, "nordland_clean_imageNames.txt"));
}

TEST_F(ReleaseDataset, BadOptionsNameTheirKey) {
  DataOptions o = options("oxford-v2");
  EXPECT_TRUE(contains(error_of([&] { load_dataset(o); }), "data.seqnet_release.dataset: unknown release dataset 'oxford-v2'"));
  DataOptions r = options("nordland-sw");
  r.seqnet_release.root = "";
  EXPECT_TRUE(contains(error_of([&] { load_dataset(r); }), "data.seqnet_release.root"));
  DataOptions s = options("nordland-sw");
  s.seqnet_release.descriptors = "";
  EXPECT_TRUE(contains(error_of([&] { load_dataset(s); }), "data.seqnet_release.descriptors"));
}

// The example configs parse, name a known dataset and keep the release's training defaults.
TEST(ReleaseConfigs, ExampleConfigsLoad) {
  for (const char* name : {"nordland-sw", "oxford-v1.0", "msls-melbourne"}) {
    SCOPED_TRACE(name);
    const ExperimentOptions o =
        load_experiment(std::string(SEQMATCHNET_SOURCE_DIR) + "/configs/release/" + name + ".yaml", {});
    EXPECT_EQ(o.data.source, DataSource::kSeqnetRelease);
    EXPECT_EQ(o.data.seqnet_release.dataset, name);
    EXPECT_EQ(o.data.seqnet_release.root, "seqnet-release");
    EXPECT_EQ(o.train.optimizer, OptimizerKind::kSgd);
    EXPECT_DOUBLE_EQ(o.train.lr, 0.001);
  }
}

}  // namespace release_dataset_test
}  // namespace seqmatchnet
