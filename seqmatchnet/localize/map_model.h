#pragma once
// The map's model: how one frame, a camera image or a descriptor row, becomes a row of the map's
// space, exactly as the map's reference frames did when it was built (map_build.h embeds them
// through this class too).
//
//   input      image -> input row                        model (model.pt, TorchScript)
//   patchnorm  patchnorm_descriptor, map's size, patch   none: L2 norm; transform: forward()
//   pixels     thumbnail_pixels, map's size, channels    cnn / image_model: embed_pixels()
//   descriptors  (images cannot be embedded)             none: L2 norm; transform: forward()
//
// The export is the bundle's own model.pt, loaded with torch::jit and verified as every export
// is (model/export.h: each parameter against its SHA-256, verify(), the provenance).

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "seqmatchnet/localize/map_manifest.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

// What an export says it takes and gives (read_export_facts).
struct ExportFacts {
  MapModelKind kind = MapModelKind::kTransform;
  int64_t seq_len = 0;                  // the L it was trained (or exported) with
  int64_t in_dim = 0, out_dim = 0;      // values per frame in (H * W * C for an image model), out
  int64_t width = 0, height = 0, channels = 0;  // an image model's training frames
};

// Loads and verifies the export at `path`. UserError naming the file when it is missing,
// damaged, or not a frame model (a sequence descriptor export: "takes a transform, cnn or
// image_model export").
ExportFacts read_export_facts(const std::string& path);

class MapModel {
 public:
  // The model of a map described by `manifest`, from `model_path` ("" when manifest.model is
  // none). `precision`: fp32 or bf16 (resolved): bf16 runs the export's forward under LibTorch's
  // autocast (runtime/bf16_autocast.h) and re-normalises its output in float32. UserError when the
  // export is damaged or is not what the manifest says ("maps/a/model.pt: a cnn for 64x32 frames
  // of 1 channel, the manifest says 32x16 of 1").
  MapModel(const MapManifest& manifest, const std::string& model_path, Precision precision);
  ~MapModel();
  MapModel(MapModel&&) noexcept;

  // One decoded image (CV_8U or CV_16U, 1 or 3 channels, BGR) -> its input row: [input.dim]
  // float32 patchnorm values, or [H, W, C] float32 pixels 0..255; resized to the map's size when
  // it has another. UserError for a map of descriptors made elsewhere ("the map was built from
  // descriptors: give descriptors, not images").
  torch::Tensor input_of(const cv::Mat& image) const;

  // Rows of inputs -> [B, dim] float32 embedded rows, L2-normalised, without gradient:
  // inputs [B, input.dim] float32 (patchnorm, descriptors) or [B, H, W, C] uint8 or float 0..255
  // (pixels). A transform runs in chunks of 8192 rows (as `match --model`), an image model in
  // chunks of 256 frames.
  torch::Tensor embed(const torch::Tensor& inputs) const;

  // Whether `image` is of another size than the map's frames (input_of resizes it).
  bool resizes(const cv::Mat& image) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seqmatchnet
