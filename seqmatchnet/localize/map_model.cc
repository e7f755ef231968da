#include "seqmatchnet/localize/map_model.h"

#include <fmt/format.h>
#include <torch/script.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/images/frame_features.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/runtime/bf16_autocast.h"
#include "seqmatchnet/runtime/error_line.h"

namespace seqmatchnet {

namespace {

// Rows per forward pass: a transform's as TorchScriptTransform::embed (so a map's rows are
// `match --model`'s), an image model's small enough for its activations.
constexpr int64_t kTransformChunk = 8192;
constexpr int64_t kImageChunk = 256;

torch::jit::Module load_module(const std::string& path) {
  try {
    torch::jit::Module m = torch::jit::load(path, torch::kCPU);
    m.eval();
    return m;
  } catch (const std::exception& e) {
    throw UserError(path + ": LibTorch cannot read it: " + first_error_line(e, std::string::npos));
  }
}

ExportFacts facts_of(const std::string& path, const ExportSummary& summary, const torch::jit::Module& m) {
  ExportFacts f;
  // The frame models' names are the map's; a window model (smoothing, delta, seqnet) has none.
  const std::optional<MapModelKind> kind = parse_choice<MapModelKind>(choice_name(summary.kind));
  if (!kind || *kind == MapModelKind::kNone) {
    throw UserError(path + ": a " + choice_name(summary.kind) +
                    " export (one descriptor per window of frames): a map takes a transform, cnn or image_model export");
  }
  f.kind = *kind;
  f.seq_len = summary.metadata.seq_len;
  f.in_dim = summary.metadata.in_dim;
  f.out_dim = summary.metadata.out_dim;
  if (f.kind != MapModelKind::kTransform) {
    f.width = m.attr("image_width").toInt();
    f.height = m.attr("image_height").toInt();
    f.channels = m.attr("image_channels").toInt();
  }
  return f;
}

}  // namespace

ExportFacts read_export_facts(const std::string& path) {
  const ExportSummary summary = inspect_export(path);  // loads and verifies
  return facts_of(path, summary, load_module(path));
}

struct MapModel::Impl {
  MapManifest manifest;
  Precision precision = Precision::kFp32;
  mutable torch::jit::Module module;

  torch::Tensor run(const torch::Tensor& rows) const {
    const bool bf16 = precision == Precision::kBf16;
    torch::Tensor out;
    {
      const Bf16Autocast autocast(c10::DeviceType::CPU, bf16);
      if (manifest.model == MapModelKind::kTransform) {
        out = module.forward({rows}).toTensor();
      } else {
        out = module.get_method("embed_pixels")({rows}).toTensor();
      }
    }
    if (!bf16) return out;
    return l2_normalise(out.to(torch::kFloat32));  // the norm autocast left in bf16, in float32
  }
};

MapModel::MapModel(const MapManifest& manifest, const std::string& model_path, Precision precision)
    : impl_(std::make_unique<Impl>()) {
  if (precision == Precision::kAuto) throw std::logic_error("MapModel: resolve precision auto first");
  impl_->manifest = manifest;
  impl_->precision = precision;
  if (manifest.model == MapModelKind::kNone) return;
  const ExportSummary summary = inspect_export(model_path);
  impl_->module = load_module(model_path);
  const ExportFacts f = facts_of(model_path, summary, impl_->module);
  const MapInput& in = manifest.input;
  if (f.kind != manifest.model) {
    throw UserError(fmt::format("{}: a {} export, the manifest says {}", model_path, choice_name(f.kind), choice_name(manifest.model)));
  }
  if (f.kind == MapModelKind::kTransform && (f.in_dim != in.dim || f.out_dim != manifest.dim)) {
    throw UserError(fmt::format("{}: a transform of {}-D descriptors to {}-D, the manifest says {}-D to {}-D", model_path,
                                f.in_dim, f.out_dim, in.dim, manifest.dim));
  }
  if (f.kind != MapModelKind::kTransform &&
      (f.width != in.width || f.height != in.height || f.channels != in.channels || f.out_dim != manifest.dim)) {
    throw UserError(fmt::format("{}: a {} for {}x{} frames of {} channel(s) giving {}-D, the manifest says {}x{} of {} "
                                "giving {}-D",
                                model_path, choice_name(f.kind), f.width, f.height, f.channels, f.out_dim, in.width,
                                in.height, in.channels, manifest.dim));
  }
}

MapModel::~MapModel() = default;
MapModel::MapModel(MapModel&&) noexcept = default;

torch::Tensor MapModel::input_of(const cv::Mat& image) const {
  const MapInput& in = impl_->manifest.input;
  switch (in.kind) {
    case MapInputKind::kPatchnorm: {
      const PatchNormGeometry g{static_cast<int>(in.width), static_cast<int>(in.height), static_cast<int>(in.patch)};
      std::vector<float> row = patchnorm_descriptor(image, g);
      return torch::from_blob(row.data(), {static_cast<int64_t>(row.size())}, torch::kFloat32).clone();
    }
    case MapInputKind::kPixels: {
      std::vector<float> pixels = thumbnail_pixels(image, static_cast<int>(in.width), static_cast<int>(in.height),
                                                   static_cast<int>(in.channels));
      return torch::from_blob(pixels.data(), {in.height, in.width, in.channels}, torch::kFloat32).clone();
    }
    case MapInputKind::kDescriptors:
      break;
  }
  throw UserError("the map was built from descriptors made elsewhere (map --descriptors): give descriptors, not images");
}

bool MapModel::resizes(const cv::Mat& image) const {
  const MapInput& in = impl_->manifest.input;
  return in.kind != MapInputKind::kDescriptors && (image.cols != in.width || image.rows != in.height);
}

torch::Tensor MapModel::embed(const torch::Tensor& inputs) const {
  const torch::NoGradGuard no_grad;
  const MapManifest& m = impl_->manifest;
  if (m.model == MapModelKind::kNone) return l2_normalise(inputs.to(torch::kFloat32));
  const int64_t chunk = m.model == MapModelKind::kTransform ? kTransformChunk : kImageChunk;
  return map_row_chunks(inputs, chunk, [&](const torch::Tensor& rows) { return impl_->run(rows); });
}

}  // namespace seqmatchnet
