#include "seqmatchnet/data/release/release_dataset.h"

#include <filesystem>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/release/release_layout.h"

namespace seqmatchnet {

namespace {

void require_descriptor_file(const std::string& file, const ReleaseOptions& options, const ReleasePreset& preset) {
  if (!std::filesystem::exists(file)) {
    // The descriptors are the one part of the release not shipped with the struct files.
    throw UserError(file + ": file not found (the authors publish the NetVLAD descriptors at " + preset.descriptor_url +
                    "; put them under " + (std::filesystem::path(options.root) / "descData" / options.descriptors).string() +
                    "/)");
  }
}

Traversal load_release_traversal(const std::string& name, const ResolvedReleaseTraversal& t, const ReleaseOptions& options,
                                 const ReleasePreset& preset) {
  const std::string& file = t.files.descriptors;
  require_descriptor_file(file, options, preset);
  DescriptorStats stats;
  torch::Tensor descriptors = read_descriptor_tensor(file, &stats);
  if (descriptors.size(0) != t.rows) {
    throw UserError(file + ": " + std::to_string(descriptors.size(0)) + " rows, expected " + std::to_string(t.rows) +
                    " (one per line of " + t.files.names + ")");
  }
  if (stats.zero_rows > 0) {
    spdlog::warn("{}: {} all-zero descriptor rows (kept; their distance to every frame is sqrt(2))", file, stats.zero_rows);
  }
  return make_traversal(name, std::move(descriptors), t.positions, t.seq_bounds);
}

std::vector<int64_t> flatten(const FrameRanges& ranges) {
  std::vector<int64_t> out;
  for (const auto& [b, e] : ranges) {
    out.push_back(b);
    out.push_back(e);
  }
  return out;
}

// Sets `split` to the release's, warning when the config asked for something else.
void set_split(SplitOptions& split, const ResolvedReleaseSplit& release, const std::string& key) {
  const SplitOptions want{flatten(release.reference), flatten(release.query)};
  if (split.is_set() && (split.reference != want.reference || split.query != want.query)) {
    spdlog::warn("{}: replaced by the frames of {} (data.source: seqnet-release defines its splits)", key,
                 release.struct_file);
  }
  split = want;
}

void set_radius(double& radius, double value, double default_value, const std::string& key, const std::string& why) {
  if (radius != value && radius != default_value) {
    spdlog::warn("{}: {} replaced by {} ({})", key, fmt::format("{}", radius), fmt::format("{}", value), why);
  }
  radius = value;
}

}  // namespace

Dataset load_release_dataset(const DataOptions& given) {
  const ReleaseOptions& o = given.seqnet_release;
  const ResolvedRelease release = resolve_release(o.root, o.dataset, o.descriptors);
  Dataset data;
  data.options = given;
  DataOptions& options = data.options;
  data.reference = load_release_traversal("reference", release.reference, o, release.preset);
  data.query = load_release_traversal("query", release.query, o, release.preset);
  require_same_dim(data.reference, data.query, release.reference.files.descriptors, release.query.files.descriptors);

  set_split(options.splits.train, release.train, "data.splits.train");
  set_split(options.splits.val, release.val, "data.splits.val");
  set_split(options.splits.test, release.test, "data.splits.test");
  const RadiusOptions defaults;
  const std::string train = release.train.struct_file;
  set_radius(options.radius.train_positive, release.train_positive, defaults.train_positive, "data.radius.train_positive",
             "sqrt(nonTrivPosDistSqThr) of " + train);
  set_radius(options.radius.train_negative, release.train_negative, defaults.train_negative, "data.radius.train_negative",
             "posDistThr of " + train);
  const double eval = o.eval_radius > 0 ? o.eval_radius : release.eval_radius;
  set_radius(options.radius.eval, eval, defaults.eval, "data.radius.eval",
             "set it with data.seqnet_release.eval_radius");
  spdlog::info("{}: {} reference and {} query frames, {}-D; radii in {}: eval {}, train positive {}, negative {}",
               o.dataset, data.reference.size(), data.query.size(), data.reference.dim(), release.preset.units,
               options.radius.eval, options.radius.train_positive, options.radius.train_negative);
  return data;
}

void require_release_descriptor_files(const ReleaseOptions& options) {
  const ReleasePreset& preset = find_release_preset(options.dataset);
  for (const bool query : {false, true}) {
    require_descriptor_file(release_traversal_paths(options.root, preset, options.descriptors, query).descriptors,
                            options, preset);
  }
}

}  // namespace seqmatchnet
