#include "seqmatchnet/experiment/image_sources.h"

#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/model/image_descriptors.h"
#include "seqmatchnet/provenance/file_hasher.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

// The options that change descriptors, as resolved (patchnorm's default size written out, so that
// `size: [64, 32]` and no size share a key), and not the batch nor where they are cached.
// `precision`: the model's, resolved.
std::string options_text(const DescribeOptions& o, Precision precision) {
  std::string t = "every_nth " + std::to_string(o.every_nth);
  if (o.method == DescribeMethod::kPatchNorm) {
    const PatchNormGeometry g = o.patchnorm_geometry();
    return t + fmt::format(" patchnorm {}x{} patch {}", g.width, g.height, g.patch);
  }
  t += " model";
  for (int64_t s : o.size) t += " size " + std::to_string(s);
  for (double m : o.mean) t += fmt::format(" mean {}", m);
  for (double s : o.std) t += fmt::format(" std {}", s);
  return t + " precision " + choice_name(precision);
}

std::string cache_file_for(const std::string& images, const DescribeOptions& o, const std::string& key) {
  std::string stem = fs::path(images).lexically_normal().filename().string();
  if (stem.empty() || stem == ".") stem = fs::path(images).lexically_normal().parent_path().filename().string();
  stem = fs::path(stem).stem().string();
  // A traversal folder's list (DIR/images.txt) is named by its folder.
  if (stem == "images" && fs::path(images).extension() == ".txt") {
    stem = fs::path(images).lexically_normal().parent_path().filename().string();
  }
  return (fs::path(o.cache) / (stem + "-" + key.substr(0, 16) + ".npy")).string();
}

}  // namespace

namespace {

// The SHA-256 of `text`, then (with_model) the describe model's contents, then every frame's
// name and contents (or the video's).
std::string source_key(const std::string& images, const DescribeOptions& o, std::string text, bool with_model) {
  const ImageSource source = open_image_source(images, o.every_nth);
  FileHasher hasher((fs::path(o.cache) / ".hash-cache.json").string());
  if (with_model) text += "model " + hasher.hash(o.model).sha256 + "\n";
  if (source.kind == ImageSourceKind::kVideo) {
    text += "video " + hasher.hash(images).sha256 + "\n";
  } else {
    for (const FrameRef& f : source.frames) text += f.name + " " + hasher.hash(f.file).sha256 + "\n";
  }
  if (fs::is_directory(o.cache)) hasher.save();
  return sha256_hex(text);
}

}  // namespace

std::string image_descriptor_key(const std::string& images, const DescribeOptions& o, const torch::Device& device) {
  // v2 for a model: since its images go in channels-last its fp32 descriptors moved by float32's
  // rounding (~4e-7), and the precision is part of the key. Patchnorm's are as they were.
  const bool model = o.method == DescribeMethod::kModel;
  const std::string version = model ? "v2" : "v1";
  const std::string text = options_text(o, model ? resolve_precision(o.precision, device) : Precision::kFp32);
  return source_key(images, o, "seqmatchnet image descriptors " + version + "\n" + text + "\n", model);
}

std::string cached_image_pixels(const std::string& images, const DescribeOptions& o, int64_t channels) {
  fs::create_directories(o.cache);
  std::string size = "own size";
  if (!o.size.empty()) size = fmt::format("{}x{}", o.size[0], o.size[1]);
  const std::string key = source_key(images, o, fmt::format("seqmatchnet image pixels v1\nevery_nth {} size {} channels {}\n",
                                                              o.every_nth, size, channels),
                                     /*with_model=*/false);
  const std::string file = (fs::path(cache_file_for(images, o, key)).replace_extension("").string()) + "-pixels.npy";
  if (fs::is_regular_file(file)) {
    spdlog::info("{}: pixels from the cache, {}", images, file);
    return file;
  }
  const ImageStack stack = decode_image_pixels(images, o, channels);
  write_npy_image_stack(file, stack);
  spdlog::info("{}: {} frames decoded ({}x{}, {} channel{}), cached as {}", images, stack.frames, stack.width, stack.height,
               channels, channels == 1 ? "" : "s", file);
  return file;
}

std::string cached_image_descriptors(const std::string& images, const DescribeOptions& o, const torch::Device& device) {
  fs::create_directories(o.cache);
  const std::string key = image_descriptor_key(images, o, device);
  const std::string file = cache_file_for(images, o, key);
  if (fs::is_regular_file(file)) {
    spdlog::info("{}: descriptors from the cache, {}", images, file);
    return file;
  }
  const ImageDescriptors d = describe_images(images, o, device, torch::get_num_threads());
  write_image_descriptors(file, d);
  spdlog::info("{}: {} frames described, cached as {}", images, d.frames.size(), file);
  return file;
}

DataOptions resolve_image_sources(const DataOptions& data, const torch::Device& device, int64_t pixel_channels) {
  DataOptions out = data;
  if (data.source != DataSource::kFiles) return out;
  for (TraversalFilesOptions* t : {&out.reference, &out.query}) {
    if (!t->traversal.empty()) {
      const TraversalFolder folder = read_traversal_folder(t->traversal);
      t->images = folder.images;
      t->positions = folder.positions;
      t->seq_bounds = folder.seq_bounds;
      t->traversal.clear();  // resolved: the run's config.yaml names the folder's files
    }
    if (t->images.empty()) continue;
    t->descriptors = cached_image_descriptors(t->images, data.describe, device);
    if (pixel_channels > 0) t->pixels = cached_image_pixels(t->images, data.describe, pixel_channels);
  }
  return out;
}

Dataset load_experiment_dataset(const DataOptions& data, const torch::Device& device, int64_t pixel_channels) {
  return load_dataset(resolve_image_sources(data, device, pixel_channels));
}

}  // namespace seqmatchnet
