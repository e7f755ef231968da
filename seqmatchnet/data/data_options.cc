#include "seqmatchnet/data/data_options.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/release/release_presets.h"

namespace seqmatchnet {

namespace {

// A split key holds [begin, end) pairs, increasing and disjoint.
void check_range(const std::vector<int64_t>& range, const std::string& key) {
  if (range.empty()) return;
  bool ok = range.size() % 2 == 0;
  for (size_t i = 0; ok && i < range.size(); i += 2) {
    ok = range[i] >= 0 && range[i + 1] > range[i] && (i == 0 || range[i] >= range[i - 1]);
  }
  if (!ok) {
    std::string got = "[";
    for (size_t i = 0; i < range.size(); ++i) got += (i ? ", " : "") + std::to_string(range[i]);
    throw UserError(key + ": expected [begin, end) with 0 <= begin < end, or several such pairs [b0, e0, b1, e1, ...] " +
                    "in increasing order without overlap, got " + got + "]");
  }
}

void check_files(const TraversalFilesOptions& files, const std::string& prefix) {
  if (!files.traversal.empty()) {
    for (const auto& [key, value] : {std::pair{"images", &files.images}, {"positions", &files.positions},
                                     {"seq_bounds", &files.seq_bounds}, {"descriptors", &files.descriptors}}) {
      require(value->empty(), prefix, key, "no file with traversal (the folder " + files.traversal + " holds them), got '" +
                                               *value + "'");
    }
    return;
  }
  require(!files.descriptors.empty() || !files.images.empty() || !files.pixels.empty(), prefix, "descriptors",
          "a descriptor file (.npy or file.h5:/dataset), images (a folder, a .txt list or a video), or pixels (a uint8 "
          ".npy), for data.source: files");
  require(!files.positions.empty(), prefix, "positions", "a positions file (.npy, .csv, .txt or HDF5) for data.source: files");
}

}  // namespace

void ReleaseOptions::check(const std::string& prefix) const {
  require(!root.empty(), prefix, "root", "the folder of the authors' release (holding descData/ and structFiles/)");
  find_release_preset(dataset, config_key(prefix, "dataset"));
  require(!descriptors.empty(), prefix, "descriptors", "a subfolder of ROOT/descData/ (the release's is netvlad-pytorch)");
  require(eval_radius >= 0, prefix, "eval_radius",
          "a radius >= 0 (0 = the paper's for the dataset), got " + std::to_string(eval_radius));
}

void DataOptions::check(const std::string& prefix) const {
  if (source == DataSource::kSynthetic) synthetic.check(config_key(prefix, "synthetic"));
  if (source == DataSource::kFiles) {
    check_files(reference, config_key(prefix, "reference"));
    check_files(query, config_key(prefix, "query"));
    if (!reference.images.empty() || !query.images.empty() || !reference.traversal.empty() || !query.traversal.empty()) {
      describe.check(config_key(prefix, "describe"));
    }
  }
  if (source == DataSource::kSeqnetRelease) seqnet_release.check(config_key(prefix, "seqnet_release"));
  for (const auto& [name, split] : {std::pair{"train", &splits.train}, {"val", &splits.val}, {"test", &splits.test}}) {
    const std::string key = config_key(prefix, std::string("splits.") + name);
    check_range(split->reference, key + ".reference");
    check_range(split->query, key + ".query");
    require(split->reference.empty() == split->query.empty(), key, split->reference.empty() ? "reference" : "query",
            "a range for both traversals or for neither");
  }
  require(query_frame_drop >= 0 && query_frame_drop < 0.95, prefix, "query_frame_drop",
          "a share of query frames in [0, 0.95) to drop, got " + std::to_string(query_frame_drop));
  const std::string r = config_key(prefix, "radius");
  require(radius.eval > 0, r, "eval", "a positive radius, got " + std::to_string(radius.eval));
  require(radius.train_positive > 0, r, "train_positive", "a positive radius, got " + std::to_string(radius.train_positive));
  require(radius.train_negative >= radius.train_positive, r, "train_negative",
          "a radius >= train_positive (" + std::to_string(radius.train_positive) + "), got " +
              std::to_string(radius.train_negative));
}

}  // namespace seqmatchnet
