#pragma once
// How images become descriptors: the `data.describe` section of an experiment and the options
// of `seqmatchnet describe` (which fill the same struct from its flags).
//
//   data:
//     reference: {images: drive1/, positions: drive1_positions.npy}
//     describe: {method: patchnorm, size: [64, 32], patch: 8}
//     describe: {method: model, model: netvlad.pt, size: [640, 480], batch: 16}

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/data/images/frame_features.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

enum class DescribeMethod {
  kPatchNorm,  // built in: SeqSLAM's patch-normalised thumbnail (frame_features.h)
  kModel,      // a TorchScript image model: [B, 3, H, W] RGB in, [B, D] descriptors out
};
constexpr std::array<Choice<DescribeMethod>, 2> choices(DescribeMethod) {
  return {{{DescribeMethod::kPatchNorm, "patchnorm"}, {DescribeMethod::kModel, "model"}}};
}

struct DescribeOptions {
  DescribeMethod method = DescribeMethod::kPatchNorm;  // patchnorm | model
  std::string model;          // the TorchScript file (method: model)
  // [width, height] to resize every image to. Empty: 64 x 32 for patchnorm; for a model, the
  // images as they are (then they must all have one size).
  std::vector<int64_t> size;
  int64_t patch = 8;          // patchnorm: patch side in pixels; must divide both sides of size
  std::vector<double> mean = {0.485, 0.456, 0.406};  // model: per-channel RGB normalisation (ImageNet's)
  std::vector<double> std = {0.229, 0.224, 0.225};
  int64_t batch = 32;         // model: images per forward pass
  int64_t every_nth = 1;      // keep every n-th frame of a folder, list or video (1 = all)
  // model: its convolutions and linear layers in fp32, or bf16 through LibTorch's autocast
  // (runtime/precision.h); auto: bf16 where the CPU has bf16 instructions or on CUDA.
  Precision precision = Precision::kAuto;
  // Experiments: where the descriptors of data.*.images are kept, one file per (images,
  // options), so that train, eval and figures describe them once (experiment/image_sources.h).
  std::string cache = "runs/descriptor-cache";

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("method", method);
    v("model", model);
    v("size", size);
    v("patch", patch);
    v("mean", mean);
    v("std", std);
    v("batch", batch);
    v("every_nth", every_nth);
    v("precision", precision);
    v("cache", cache);
  }
  // Throws UserError("<prefix>.<key>: expected ...") for a model method without a model, a model
  // with method patchnorm (it would be ignored), a size
  // that is not two positive numbers, a patch that does not divide the size, a mean / std that
  // is not three numbers (std > 0), batch or every_nth < 1.
  void check(const std::string& prefix) const;

  // The patchnorm geometry and the model input these options ask for.
  PatchNormGeometry patchnorm_geometry() const;
  ModelInputOptions model_input_options() const;
};

// "64x32" -> {64, 32}; throws UserError("<what>: expected WIDTHxHEIGHT, e.g. 64x32, found '...'").
std::vector<int64_t> parse_image_size(const std::string& text, const std::string& what);

}  // namespace seqmatchnet
