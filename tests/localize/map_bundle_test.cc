// Map bundles: built, loaded back as written, refused when damaged or incomplete, and written
// whole or not at all.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/localize/map_build.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/transform.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

class MapBundleTest : public test::TempFolderTest {
 protected:
  MapBundleTest() : TempFolderTest("map_bundle_") {}

  // Descriptor files of n frames: [n, d] rows, [n, 2] UTM positions of zone 32N near Trondheim.
  MapSource descriptor_files(int64_t n, int64_t d, int64_t seed) {
    write_tensor(path("r.npy"), test::unit_rows(n, d, seed) * 3.0);  // not unit: the map normalises
    torch::Tensor positions = torch::empty({n, 2}, torch::kFloat64);
    for (int64_t i = 0; i < n; ++i) {
      positions[i][0] = 569000.0 + 2.0 * i;
      positions[i][1] = 7034000.0;
    }
    write_tensor(path("p.npy"), positions);
    std::string names;
    for (int64_t i = 0; i < n; ++i) names += "frame" + std::to_string(i) + ".jpg\n";
    write_file("n.txt", names);
    MapSource s;
    s.descriptors = path("r.npy");
    s.positions = path("p.npy");
    s.names = path("n.txt");
    return s;
  }
};

TEST_F(MapBundleTest, LoadsBackWhatWasBuiltWithLatLonAndAModel) {
  const MapSource source = descriptor_files(40, 12, 1);
  // A transform export of 12-D descriptors to 6-D.
  ModelOptions t;
  t.out_dim = 6;
  SeqMatchTransform transform = make_transform(t, 12);
  export_torchscript(transform, 4, path("model.pt"));
  MapBuildOptions o;
  o.out = path("map");
  o.utm_zone = 32;
  o.precision = Precision::kFp32;
  MapModelSource model;
  model.export_file = path("model.pt");
  const MapManifest built = build_map(source, model, o);
  EXPECT_EQ(built.seq_len, 4);  // the export's
  EXPECT_EQ(built.dim, 6);
  EXPECT_EQ(built.input.kind, MapInputKind::kDescriptors);
  EXPECT_EQ(built.input.dim, 12);

  const LoadedMap map = load_map(path("map"));
  EXPECT_EQ(map.manifest.frames, 40);
  EXPECT_EQ(map.manifest.model, MapModelKind::kTransform);
  EXPECT_EQ(map.names[3], "frame3.jpg");
  // The rows are the export's embedding of the descriptors (as `match --model` makes them).
  const TorchScriptTransform reloaded(path("model.pt"));
  EXPECT_TRUE(torch::equal(map.descriptors, reloaded.embed(read_descriptor_tensor(path("r.npy")))));
  // Lat / lon of zone 32N: Trondheim, about 63.43 N, 10.40 E.
  ASSERT_TRUE(map.latlon.defined());
  EXPECT_NEAR(map.latlon[0][0].item<double>(), 63.43, 0.05);
  EXPECT_NEAR(map.latlon[0][1].item<double>(), 10.40, 0.05);
  EXPECT_TRUE(fs::is_regular_file(path("map/report.html")));
  EXPECT_TRUE(fs::is_regular_file(path("map/model.pt")));
  // Nothing beside the map but the inputs: the staging folder is gone.
  for (const auto& entry : fs::directory_iterator(dir())) {
    EXPECT_EQ(entry.path().filename().string().find(".map."), std::string::npos) << entry.path();
  }
}

TEST_F(MapBundleTest, ADamagedOrIncompleteMapIsOneLine) {
  MapBuildOptions o;
  o.out = path("map");
  build_map(descriptor_files(30, 8, 2), {}, o);
  ASSERT_NO_THROW(load_map(path("map")));
  // One flipped byte in the descriptors.
  {
    std::fstream f(path("map/descriptors.npy"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  EXPECT_EQ(test::error_of([&] { load_map(path("map")); }),
            path("map") + "/descriptors.npy: damaged: its SHA-256 is not the manifest's");
  fs::remove(path("map/manifest.json"));
  EXPECT_EQ(test::error_of([&] { load_map(path("map")); }),
            path("map") + "/: no manifest.json (expected a map bundle written by `seqmatchnet map`)");
  EXPECT_EQ(test::error_of([&] { load_map(path("nowhere")); }), path("nowhere") + "/: map not found");
}

TEST_F(MapBundleTest, ABrokenManifestIsOneLineNamingTheKey) {
  MapBuildOptions o;
  o.out = path("map");
  build_map(descriptor_files(30, 8, 3), {}, o);
  std::string text = test::read_file(path("map/manifest.json"));
  write_file("map/manifest.json", text.substr(0, text.size() / 2));
  EXPECT_EQ(test::error_of([&] { load_map(path("map")); }), path("map") + "/manifest.json: damaged: not valid JSON");
  nlohmann::json j = nlohmann::json::parse(text);
  j["seq_len"] = "five";
  write_file("map/manifest.json", j.dump());
  EXPECT_TRUE(test::contains(test::error_of([&] { load_map(path("map")); }), "manifest.json: seq_len: expected a whole number"));
  j = nlohmann::json::parse(text);
  j["format_version"] = 99;
  write_file("map/manifest.json", j.dump());
  EXPECT_TRUE(test::contains(test::error_of([&] { load_map(path("map")); }),
                             "manifest.json: format_version: expected 1 (this build reads maps of that version), found 99"));
}

TEST_F(MapBundleTest, AnEarlierMapIsReplacedOnlyWhenAskedAndAFailedBuildLeavesIt) {
  MapBuildOptions o;
  o.out = path("map");
  build_map(descriptor_files(30, 8, 4), {}, o);
  const std::string manifest = test::read_file(path("map/manifest.json"));
  EXPECT_EQ(test::error_of([&] { build_map(descriptor_files(30, 8, 5), {}, o); }),
            path("map") + "/: holds a map already (give --overwrite to replace it)");
  o.overwrite = true;
  MapSource bad = descriptor_files(30, 8, 5);
  write_file("short_names.txt", "a\nb\n");
  bad.names = path("short_names.txt");
  EXPECT_TRUE(test::contains(test::error_of([&] { build_map(bad, {}, o); }), "short_names.txt has 2 lines"));
  EXPECT_EQ(test::read_file(path("map/manifest.json")), manifest);  // the earlier map is intact
  build_map(descriptor_files(30, 8, 6), {}, o);
  EXPECT_NE(test::read_file(path("map/manifest.json")), manifest);
  fs::create_directories(path("notes"));
  write_file("notes/todo.txt", "mine");
  o.out = path("notes");
  EXPECT_EQ(test::error_of([&] { build_map(descriptor_files(30, 8, 7), {}, o); }),
            path("notes") + "/: exists and is not a map bundle (expected a new folder or an earlier map)");
  EXPECT_EQ(test::read_file(path("notes/todo.txt")), "mine");
  size_t leftovers = 0;
  for (const auto& entry : fs::directory_iterator(dir())) leftovers += entry.path().filename().string()[0] == '.';
  EXPECT_EQ(leftovers, 0u);
}

TEST_F(MapBundleTest, AModelForOtherDescriptorsIsRefusedBeforeAnythingIsWritten) {
  export_torchscript(make_transform(ModelOptions{}, 16), 5, path("model16.pt"));
  MapBuildOptions o;
  o.out = path("map");
  MapModelSource model;
  model.export_file = path("model16.pt");
  EXPECT_EQ(test::error_of([&] { build_map(descriptor_files(30, 8, 8), model, o); }),
            path("model16.pt") + ": model is for 16-D descriptors, the map's frames are 8-D (" + path("r.npy") + ")");
  EXPECT_FALSE(fs::exists(path("map")));
}

}  // namespace
}  // namespace seqmatchnet
