// Checkpoints and exports that users already have keep working: the files of
// tests/fixtures/checkpoints-0.1.0 (every model kind, written by seqmatchnet 0.1.0 before the one
// model interface) load with this build and give exactly the results that build recorded.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace legacy_files_test {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kFixtures = fs::path(SEQMATCHNET_SOURCE_DIR) / "tests" / "fixtures" / "checkpoints-0.1.0";

json read_json(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

// Each test works on its own copy of the fixtures (their config names the data relative to the
// folder it runs in), so that nothing is written beside the checked-in files and parallel tests
// do not meet.
class FixtureCopyTest : public test::TempFolderTest {
 protected:
  FixtureCopyTest() : TempFolderTest("legacy_files_") {}
  void SetUp() override {
    TempFolderTest::SetUp();
    fs::copy(kFixtures, files());
  }
  fs::path files() const { return dir() / "fixtures"; }
  test::RunResult run(const std::string& args) const { return test::run_seqmatchnet_in(files(), args); }
};

class LegacyFiles : public FixtureCopyTest, public ::testing::WithParamInterface<std::string> {};

// The curve's thresholds are distances, and the distances moved by up to a few 1e-7 when patch
// normalisation was made bit-exact to the published Nordland descriptors (float32 pairwise sums
// as NumPy takes them, where 0.1.0 summed in double); every ranking, and so every recall and
// precision, stayed exactly as it was.
constexpr double kThresholdTolerance = 1e-5;

// Every key 0.1.0 wrote into precision_recall is still there with the same value (thresholds to
// kThresholdTolerance); keys added since (mean_margin, the thresholds at the operating points)
// are new information and are not compared.
void expect_same_precision_recall(const json& now, const json& then, const std::string& kind) {
  for (const auto& [key, value] : then.items()) {
    ASSERT_TRUE(now.contains(key)) << kind << ": precision_recall." << key << " is gone";
    if (key != "curve") {
      EXPECT_EQ(now.at(key), value) << kind << ": precision_recall." << key;
      continue;
    }
    EXPECT_EQ(now.at("curve").at("recall"), value.at("recall")) << kind;
    EXPECT_EQ(now.at("curve").at("precision"), value.at("precision")) << kind;
    const json& thresholds_now = now.at("curve").at("threshold");
    const json& thresholds_then = value.at("threshold");
    ASSERT_EQ(thresholds_now.size(), thresholds_then.size()) << kind;
    for (size_t i = 0; i < thresholds_then.size(); ++i) {
      EXPECT_NEAR(thresholds_now[i].get<double>(), thresholds_then[i].get<double>(), kThresholdTolerance) << kind << ": threshold " << i;
    }
  }
}

// eval of the old checkpoint: the same Recall@N, recall at each radius and precision-recall
// (curve included) as 0.1.0's eval of it, to the last bit of what metrics.json prints but for
// the thresholds (see kThresholdTolerance).
TEST_P(LegacyFiles, CheckpointEvaluatesAsItDid) {
  const std::string kind = GetParam();
  const test::RunResult r = run("eval config.yaml --checkpoint " + kind + ".pt --split test --out " + path("eval"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json now = read_json(dir() / "eval" / "metrics.json");
  const json then = read_json(kFixtures / (kind + ".metrics.json"));
  for (const char* key : {"recall", "recall_at_radius", "num_queries", "num_total", "seq_len", "radius"}) {
    EXPECT_EQ(now.at(key), then.at(key)) << kind << ": " << key;
  }
  expect_same_precision_recall(now.at("precision_recall"), then.at("precision_recall"), kind);
}

// "trained on" of data given as files once said just "files"; it names the pixel files now,
// read from the same run config inside the export, so the old line is where the new one starts.
void expect_trained_on_says_at_least(const json& now, const json& then, const std::string& kind) {
  const std::string said = then.get<std::string>();
  EXPECT_EQ(now.get<std::string>().substr(0, said.size()), said) << kind << ": trained_on";
}

// The export loads, verifies and says what it is as 0.1.0 said.
TEST_P(LegacyFiles, ExportIsDescribedAsItWas) {
  const std::string kind = GetParam();
  const test::RunResult r = run("info " + kind + ".export.pt --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json now = json::parse(r.output.substr(r.output.find('{')));
  const json then = read_json(kFixtures / (kind + ".export.info.json"));
  for (const char* key : {"checksum", "model", "results", "sha256"}) {
    EXPECT_EQ(now.at(key), then.at(key)) << kind << ": " << key;
  }
  expect_trained_on_says_at_least(now.at("trained_on"), then.at("trained_on"), kind);
}

INSTANTIATE_TEST_SUITE_P(EveryKind, LegacyFiles, ::testing::Values("transform", "seqnet", "s1", "cnn", "image_model"));

class LegacyExport : public FixtureCopyTest {};

TEST_F(LegacyExport, FixedSmoothingIsDescribedAsItWas) {
  const test::RunResult r = run("info smoothing.export.pt --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json now = json::parse(r.output.substr(r.output.find('{')));
  const json then = read_json(kFixtures / "smoothing.export.info.json");
  for (const char* key : {"checksum", "model", "sha256"}) EXPECT_EQ(now.at(key), then.at(key)) << key;
  expect_trained_on_says_at_least(now.at("trained_on"), then.at("trained_on"), "smoothing");
}

// `match --model` of the old transform export: the same top-3 indices, distances and confidence.
// The confidence's radius is 0.1.0's default (10) given explicitly: without --radius, match now
// takes the radius the model was evaluated at in its training run (here 2), so that eval's
// confidence thresholds hold for match's confidence.
TEST_F(LegacyExport, TransformExportMatchesAsItDid) {
  const test::RunResult r =
      run("match --model transform.export.pt --reference summer_descriptors.npy --query winter_descriptors.npy "
          "--top-k 3 --precision fp32 --radius 10 --out " + path("top3.npy"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* suffix : {"", "_distances", "_confidence"}) {
    const std::string name = std::string("top3") + suffix + ".npy";
    EXPECT_EQ(test::read_file(path(name)), test::read_file((kFixtures / ("transform.export." + name)).string())) << name;
  }
}

}  // namespace legacy_files_test
}  // namespace seqmatchnet
