#include "seqmatchnet/data/release/release_presets.h"

#include <filesystem>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

// SeqNet's README (download.sh) publishes the Nordland and Oxford descriptors; SeqMatchNet's
// adds MSLS.
const char* const kSeqNetUrl = "https://github.com/oravus/seqNet";
const char* const kSeqMatchNetUrl = "https://github.com/oravus/SeqMatchNet";

ReleasePreset nordland(const std::string& name, const std::string& ref_season, const std::string& query_season) {
  ReleasePreset p;
  p.name = name;
  // Both seasons are the same frames of the same ride: one names file.
  p.reference = {"nordland-clean-" + ref_season + ".npy", "nordland_clean_imageNames.txt", ""};
  p.query = {"nordland-clean-" + query_season + ".npy", "nordland_clean_imageNames.txt", ""};
  p.train_struct = "nordland_train_d-40_d2-10.db";
  p.val_struct = "nordland_val_d-1_d2-1.db";
  p.test_struct = "nordland_test_d-1_d2-1.db";
  p.paper_eval_radius = 10;
  p.units = "frames";
  p.descriptor_url = kSeqNetUrl;
  return p;
}

ReleasePreset oxford(const std::string& name, const std::string& test_suffix) {
  const std::string ref = "2015-03-17-11-08-44", query = "2014-12-16-18-44-24";
  const std::string stem = name + "_" + ref + "_" + query + "_";
  ReleasePreset p;
  p.name = name;
  p.reference = {"oxford_" + ref + "_stereo_left.npy", "oxford_" + ref + "_imagenames_subsampled-2m.txt", ""};
  p.query = {"oxford_" + query + "_stereo_left.npy", "oxford_" + query + "_imagenames_subsampled-2m.txt", ""};
  p.train_struct = stem + "train_d-20_d2-5.db";
  p.val_struct = stem + "test_" + test_suffix + ".db";  // the release validates on its test split
  p.test_struct = p.val_struct;
  p.paper_eval_radius = 10;
  p.units = "metres";
  p.descriptor_url = kSeqNetUrl;
  return p;
}

ReleasePreset msls(const std::string& city) {
  const std::string stem = "msls_" + city + "_";
  ReleasePreset p;
  p.name = "msls-" + city;
  p.reference = {stem + "database.npy", stem + "database_imageNames.txt", stem + "database_seqBounds.txt"};
  p.query = {stem + "query.npy", stem + "query_imageNames.txt", stem + "query_seqBounds.txt"};
  p.train_struct = stem + "d-20_d2-5.db";
  p.val_struct = p.train_struct;
  p.test_struct = p.train_struct;
  p.split_kind = ReleaseSplitKind::kWholeCity;
  p.paper_eval_radius = 20;
  p.units = "metres";
  p.descriptor_url = kSeqMatchNetUrl;
  return p;
}

}  // namespace

const std::vector<ReleasePreset>& release_presets() {
  static const std::vector<ReleasePreset> presets = {
      nordland("nordland-sw", "summer", "winter"), nordland("nordland-sf", "spring", "fall"),
      oxford("oxford-v1.0", "d-10_d2-5"),          oxford("oxford-pnv", "d-25_d2-5"),
      msls("amman"),                               msls("austin"),
      msls("melbourne"),
  };
  return presets;
}

const ReleasePreset& find_release_preset(const std::string& name, const std::string& key) {
  std::string known;
  for (const ReleasePreset& p : release_presets()) {
    if (p.name == name) return p;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  throw UserError(key + ": unknown release dataset '" + name + "', expected one of " + known);
}

ReleaseTraversalPaths release_traversal_paths(const std::string& root, const ReleasePreset& preset,
                                              const std::string& descriptors_subfolder, bool query) {
  namespace fs = std::filesystem;
  const ReleaseTraversalNames& n = query ? preset.query : preset.reference;
  const fs::path structs = fs::path(root) / "structFiles";
  ReleaseTraversalPaths p;
  p.descriptors = (fs::path(root) / "descData" / descriptors_subfolder / n.descriptors).string();
  p.names = (structs / "imageNamesFiles" / n.names).string();
  p.seq_bounds = n.seq_bounds.empty() ? "" : (structs / "seqBoundsFiles" / n.seq_bounds).string();
  return p;
}

}  // namespace seqmatchnet
