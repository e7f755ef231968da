#include "seqmatchnet/data/dataset.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/frame_features.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/release/release_presets.h"
#include "seqmatchnet/data/release/release_dataset.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/windows.h"

namespace seqmatchnet {

void require_same_dim(const Traversal& reference, const Traversal& query, const std::string& reference_file,
                      const std::string& query_file) {
  if (reference.dim() != query.dim()) {
    throw UserError(query_file + ": descriptors are " + std::to_string(query.dim()) + "-D, expected " +
                    std::to_string(reference.dim()) + "-D like " + reference_file);
  }
}

void require_windows(const Traversal& t, int64_t seq_len, const std::string& what, const std::string& bounds) {
  if (t.size() < seq_len) {
    throw UserError(what + ": " + std::to_string(t.size()) + " frames, fewer than the sequence length " +
                    std::to_string(seq_len));
  }
  // Enough frames in all, but maybe in sequences too short for one window: then every sequence
  // distance would be infinite and Recall@N meaningless.
  if (t.size() > 0 && seq_len > 0 && !(window_starts(t.seq_bounds, seq_len) >= 0).any().item<bool>()) {
    const int64_t longest = (t.seq_bounds.select(1, 1) - t.seq_bounds.select(1, 0)).max().item<int64_t>();
    throw UserError(bounds + ": the longest sequence of " + what + " has " + std::to_string(longest) +
                    " frames, fewer than the sequence length " + std::to_string(seq_len));
  }
}

torch::Tensor read_pixel_tensor(const std::string& path) {
  ImageStack stack = read_npy_image_stack(path);
  auto* owner = new std::vector<uint8_t>(std::move(stack.pixels));
  return torch::from_blob(owner->data(), {stack.frames, stack.height, stack.width, stack.channels},
                          [owner](void*) { delete owner; }, torch::kUInt8);
}

torch::Tensor patchnorm_of_pixels(const torch::Tensor& pixels, int64_t patch, const std::string& what) {
  const int64_t n = pixels.size(0), h = pixels.size(1), w = pixels.size(2), c = pixels.size(3);
  if (patch < 1 || h % patch != 0 || w % patch != 0) {
    throw UserError(fmt::format("{}: {}x{} pixels cannot be split into {}x{} patches for the raw patchnorm descriptors "
                                "(give data.describe.patch that divides both sides, or descriptors)",
                                what, w, h, patch, patch));
  }
  const torch::Tensor frames = pixels.contiguous();
  torch::Tensor out = torch::empty({n, h * w}, torch::kFloat32);
  const PatchNormGeometry geometry{static_cast<int>(w), static_cast<int>(h), static_cast<int>(patch)};
  at::parallel_for(0, n, 16, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      cv::Mat image(static_cast<int>(h), static_cast<int>(w), c == 3 ? CV_8UC3 : CV_8UC1,
                    frames[i].data_ptr<uint8_t>());
      cv::Mat grey = image;
      if (c == 3) cv::cvtColor(image, grey, cv::COLOR_RGB2GRAY);
      const std::vector<float> d = patchnorm_descriptor(grey, geometry);
      std::copy(d.begin(), d.end(), out[i].data_ptr<float>());
    }
  });
  return out;
}

Traversal load_traversal_files(const std::string& name, const TraversalFilesOptions& files, int64_t patch) {
  DescriptorStats stats;
  torch::Tensor pixels;
  if (!files.pixels.empty()) pixels = read_pixel_tensor(files.pixels);
  torch::Tensor descriptors = files.descriptors.empty() && pixels.defined()
                                  ? patchnorm_of_pixels(pixels, patch, files.pixels)
                                  : read_descriptor_tensor(files.descriptors, &stats);
  const int64_t frames = descriptors.size(0);
  if (pixels.defined() && pixels.size(0) != frames) {
    throw UserError(files.pixels + ": " + std::to_string(pixels.size(0)) + " images, expected one per frame of " +
                    files.descriptors + " (" + std::to_string(frames) + ")");
  }
  const std::string frames_file = files.descriptors.empty() ? files.pixels : files.descriptors;
  if (stats.zero_rows > 0) {
    spdlog::warn("{}: {} all-zero descriptor rows (kept; their distance to every frame is sqrt(2))", files.descriptors,
                 stats.zero_rows);
  }
  Matrix<double> positions;
  if (files.positions.empty()) {
    positions = Matrix<double>(frames, 1);  // `match` needs no ground truth: frame index
    for (int64_t i = 0; i < positions.rows; ++i) positions(i, 0) = static_cast<double>(i);
  } else {
    positions = read_position_matrix(files.positions);
  }
  const Matrix<int64_t> bounds = files.seq_bounds.empty() ? Matrix<int64_t>() : read_seq_bounds_matrix(files.seq_bounds);
  if (positions.rows != frames) {
    throw UserError(files.positions + ": " + std::to_string(positions.rows) + " positions, expected one per frame of " +
                    frames_file + " (" + std::to_string(frames) + ")");
  }
  if (!bounds.empty() && bounds.rows != frames) {
    throw UserError(files.seq_bounds + ": " + std::to_string(bounds.rows) + " rows, expected one per frame of " +
                    frames_file + " (" + std::to_string(frames) + ")");
  }
  Traversal t = make_traversal(name, std::move(descriptors), positions, bounds);
  t.pixels = pixels;
  return t;
}

Dataset load_dataset(const DataOptions& options) {
  options.check("data");
  Dataset data;
  data.options = options;
  if (options.source == DataSource::kSeqnetRelease) {
    data = load_release_dataset(options);
  } else if (options.source == DataSource::kSynthetic) {
    const SimulatedRoute route = simulate_route(options.synthetic);
    data.reference = make_traversal("reference", route.reference.descriptors, route.reference.positions,
                                    route.reference.seq_bounds);
    data.query = make_traversal("query", route.query.descriptors, route.query.positions, route.query.seq_bounds);
  } else {
    data.reference = load_traversal_files("reference", options.reference, options.describe.patch);
    data.query = load_traversal_files("query", options.query, options.describe.patch);
    const auto frames_file = [](const TraversalFilesOptions& f) { return f.descriptors.empty() ? f.pixels : f.descriptors; };
    require_same_dim(data.reference, data.query, frames_file(options.reference), frames_file(options.query));
    if (data.reference.has_pixels() != data.query.has_pixels() ||
        (data.reference.has_pixels() && data.reference.pixels.sizes().slice(1) != data.query.pixels.sizes().slice(1))) {
      const auto shape = [](const Traversal& t) {
        return t.has_pixels() ? fmt::format("[{}]", fmt::join(t.pixels.sizes().slice(1), ", ")) : std::string("none");
      };
      throw UserError(fmt::format("{}: pixels of each frame are {}, expected {} like {}",
                                  options.query.pixels.empty() ? "data.query.pixels" : options.query.pixels,
                                  shape(data.query), shape(data.reference),
                                  options.reference.pixels.empty() ? "data.reference.pixels" : options.reference.pixels));
    }
    if (data.reference.positions.size(1) != data.query.positions.size(1)) {
      throw UserError(options.query.positions + ": positions have " + std::to_string(data.query.positions.size(1)) +
                      " columns, expected " + std::to_string(data.reference.positions.size(1)) + " like " +
                      options.reference.positions);
    }
  }
  return data;
}

namespace {

// `key` names the split range; `whole` what to name when no range is set (the whole traversal);
// `bounds` where the traversal's sequences come from.
Traversal select_range(const Traversal& t, const std::vector<int64_t>& range, const std::string& key,
                       const std::string& whole, const std::string& bounds, int64_t min_frames) {
  if (range.empty()) {
    require_windows(t, min_frames, whole, bounds);
    return t;
  }
  std::vector<std::pair<int64_t, int64_t>> ranges;
  for (size_t i = 0; i + 1 < range.size(); i += 2) {
    const int64_t begin = range[i], end = range[i + 1];
    if (end > t.size()) {
      throw UserError(key + ": [" + std::to_string(begin) + ", " + std::to_string(end) + ") is outside the " + t.name +
                      " traversal (" + std::to_string(t.size()) + " frames)");
    }
    ranges.emplace_back(begin, end);
  }
  Traversal out = t.slice(ranges);
  require_windows(out, min_frames, key, bounds);
  return out;
}

}  // namespace

std::optional<SplitData> select_split(const Dataset& data, SplitName name, bool whole_if_unset, int64_t min_frames) {
  const DataOptions& options = data.options;
  const SplitOptions& split = options.splits[name];
  if (!split.is_set() && !whole_if_unset) return std::nullopt;
  const std::string key = "data.splits." + choice_name(name);
  SplitData out;
  out.name = name;
  // Without a range the whole traversal is used: name its file (or the simulated route).
  TraversalFilesOptions reference_files = options.reference, query_files = options.query;
  if (options.source == DataSource::kSeqnetRelease) {
    const ReleaseOptions& r = options.seqnet_release;
    const ReleasePreset& preset = find_release_preset(r.dataset);
    for (auto [files, query] : {std::pair{&reference_files, false}, {&query_files, true}}) {
      const ReleaseTraversalPaths p = release_traversal_paths(r.root, preset, r.descriptors, query);
      *files = {p.descriptors, "", p.seq_bounds};
    }
  }
  const bool files = options.source != DataSource::kSynthetic;
  const std::string whole_reference = files ? reference_files.descriptors : "data.synthetic (reference traversal)";
  const std::string whole_query = files ? query_files.descriptors : "data.synthetic (query traversal)";
  const auto bounds_of = [&](const TraversalFilesOptions& f) {
    return !files ? std::string("data.synthetic.num_sequences") : f.seq_bounds.empty() ? f.descriptors : f.seq_bounds;
  };
  const std::string reference_bounds = bounds_of(reference_files);
  const std::string query_bounds = bounds_of(query_files);
  out.reference = select_range(data.reference, split.reference, key + ".reference", whole_reference, reference_bounds,
                               min_frames);
  out.query = select_range(data.query, split.query, key + ".query", whole_query, query_bounds, min_frames);
  if (options.query_frame_drop > 0) {
    const auto seed = static_cast<uint64_t>(options.query_frame_drop_seed) * 1000003u + static_cast<uint64_t>(name);
    out.query = out.query.drop_frames(options.query_frame_drop, seed);
    require_windows(out.query, min_frames, key + ".query after data.query_frame_drop", query_bounds);
  }
  return out;
}

}  // namespace seqmatchnet
