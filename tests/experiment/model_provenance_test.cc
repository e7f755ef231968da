// What a model's provenance says of it (experiment/model_provenance.h): the radius its training
// run evaluated with, which match's confidence takes, and the one line of the data that trained
// it, pixel files included.

#include "seqmatchnet/experiment/model_provenance.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace model_provenance_test {

using test::contains;

TEST(ModelProvenance, TheEvalRadiusOfARunsConfigAndOfACheckpoint) {
  EXPECT_EQ(config_eval_radius("name: x\ndata:\n  radius: {eval: 2.5, train_positive: 2}\n"), std::optional<double>(2.5));
  EXPECT_EQ(config_eval_radius(""), std::nullopt);
  EXPECT_EQ(config_eval_radius("data: {source: files}\n"), std::nullopt);
  EXPECT_EQ(config_eval_radius("data: {radius: {eval: [1, 2]}}\n"), std::nullopt);
  EXPECT_EQ(config_eval_radius("data: [unclosed\n"), std::nullopt);
  CheckpointState state;
  EXPECT_EQ(checkpoint_eval_radius(state), std::nullopt);  // format 1: no provenance
  state.provenance_json = nlohmann::json{{"config_yaml", "data:\n  radius:\n    eval: 25\n"}}.dump();
  EXPECT_EQ(checkpoint_eval_radius(state), std::optional<double>(25));
}

TEST(ModelProvenance, TheDataThatTrainedAModelNamesItsPixelFiles) {
  const nlohmann::json training = {
      {"data", {{"source", "files"}}},
      {"inputs",
       {{{"role", "data.reference.pixels"}, {"path", "/d/summer_pixels.npy"}, {"sha256", "a3b1adf1249c21c5aaaa"}},
        {{"role", "data.reference.positions"}, {"path", "/d/summer_positions.npy"}, {"sha256", "8309a8a36aa45ebd"}},
        {{"role", "data.query.pixels"}, {"path", "/d/winter_pixels.npy"}, {"sha256", "69b205192fcd54d3bbbb"}}}}};
  const std::string line = model_origin_json("best.pt", training.dump(), nlohmann::json::object())["trained_on"];
  EXPECT_TRUE(contains(line, "summer_pixels.npy (sha256 a3b1adf1249c)")) << line;
  EXPECT_TRUE(contains(line, "winter_pixels.npy (sha256 69b205192fcd)")) << line;
  EXPECT_FALSE(contains(line, "positions")) << line;
}

}  // namespace model_provenance_test
}  // namespace seqmatchnet
