#pragma once
// The `model` section of an experiment: which model.kind, and the options of each kind.

#include <array>
#include <string>
#include <vector>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/model/cnn_options.h"

namespace seqmatchnet {

// Which model `model.kind` builds (model/sequence_descriptor.h for all but the transform).
enum class ModelKind {
  kTransform,  // SeqMatchNet's frame transform (Eq. 1), matched by sequence matching (default)
  kSmoothing,  // the mean of a window's L frames, then L2 (no parameters)
  kDelta,      // the window's second half minus its first half, weights +-1/(L/2), then L2 (no parameters)
  kSeqNet,     // SeqNet: Conv1d over the window's frames, mean over time, then L2; with L = 1, w = 1 it is S1
  kCnn,        // an image model built in (model/cnn_encoder.h), trained from pixels end to end
  kImageModel, // a TorchScript backbone (model.image_model), fine-tuned from pixels (model/backbone_encoder.h)
};
constexpr std::array<Choice<ModelKind>, 6> choices(ModelKind) {
  return {{{ModelKind::kTransform, "transform"},
           {ModelKind::kSmoothing, "smoothing"},
           {ModelKind::kDelta, "delta"},
           {ModelKind::kSeqNet, "seqnet"},
           {ModelKind::kCnn, "cnn"},
           {ModelKind::kImageModel, "image_model"}}};
}

// True for the kinds that read pixels instead of descriptors (cnn, image_model).
inline bool is_image_kind(ModelKind kind) { return kind == ModelKind::kCnn || kind == ModelKind::kImageModel; }

// What follows an image model's backbone (model.head).
enum class ImageHead {
  kNone,    // the backbone's output, L2-normalised
  kLinear,  // a linear layer to model.out_dim (0: the backbone's dimension), then L2
};
constexpr std::array<Choice<ImageHead>, 2> choices(ImageHead) {
  return {{{ImageHead::kNone, "none"}, {ImageHead::kLinear, "linear"}}};
}

// True for the kinds without learnt parameters (smoothing, delta): eval uses them without a checkpoint.
inline bool is_fixed_kind(ModelKind kind) { return kind == ModelKind::kSmoothing || kind == ModelKind::kDelta; }

// How a learnt model starts training.
enum class TransformInit {
  kIdentity,  // transform: W = I, B = 0, training starts at the raw descriptors (our default);
              // seqnet: every tap I / w, bias 0, training starts at an average of the window's
              // frames (Smoothing when w = L; S1: at the raw frames)
  kRandom,    // LibTorch's default Linear / Conv1d init, as the authors' releases
};
constexpr std::array<Choice<TransformInit>, 2> choices(TransformInit) {
  return {{{TransformInit::kIdentity, "identity"}, {TransformInit::kRandom, "random"}}};
}

// YAML section `model`: which model, and its kind's options.
struct ModelOptions {
  ModelKind kind = ModelKind::kTransform;       // transform | smoothing | delta | seqnet | cnn | image_model
  int64_t out_dim = 0;                          // output dimension; 0 = the input dimension D (the paper keeps D);
                                                // smoothing and delta have no choice: 0 only
  TransformInit init = TransformInit::kIdentity;  // identity | random (transform and seqnet)
  int64_t kernel_size = 1;                      // seqnet: the Conv1d's temporal width w (SeqNet S5: 3; S1: 1),
                                                // at most the sequence length; 1 for the other kinds
  // Image models (kind cnn or image_model; out_dim > 0 adds a linear layer to that dimension).
  CnnOptions cnn;                               // kind cnn: the built-in encoder's layers
  std::string image_model;                      // kind image_model: the TorchScript backbone file
  std::vector<std::string> freeze;              // image_model: parameters whose dotted names start with one of
                                                // these stay fixed (e.g. [conv1, layer1])
  ImageHead head = ImageHead::kNone;            // image_model: none | linear
  // image_model: the backbone's input is RGB in [0, 1], each channel (x - mean) / std (ImageNet's
  // by default, as `describe --model`), [B, 3, H, W]
  std::vector<double> input_mean = {0.485, 0.456, 0.406};
  std::vector<double> input_std = {0.229, 0.224, 0.225};

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("kind", kind);
    v("out_dim", out_dim);
    v("init", init);
    v("kernel_size", kernel_size);
    v.section("cnn", cnn);
    v("image_model", image_model);
    v("freeze", freeze);
    v("head", head);
    v("input_mean", input_mean);
    v("input_std", input_std);
  }
  void check(const std::string& prefix) const;
};

}  // namespace seqmatchnet
