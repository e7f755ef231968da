#pragma once
// What every model is to the code around it: the trainer, mining, evaluation, the exports, the
// checkpoint store (model/checkpoint.h) and the map. One module type, ModelImpl, held by Model:
//
//   kind()      which model.kind it is (ModelKind, model/model_options.h)
//   input()     what it reads of a traversal: descriptors [K, D] float, pixels [K, H, W, C]
//               uint8, or windows of descriptors [B, L, D] float
//   matching()  how its outputs are compared: per-frame embeddings by sequence matching (paper
//               Eq. 4), or one descriptor per window by the Euclidean distance
//   forward()   its input -> [K, out_dim()] float32 rows, L2-normalised
//   record()    what rebuilds it (ModelRecord): checkpoints store it beside the state dict, the
//               same way for every kind, and model/model_factory.h's rebuild_model reads it
//
// Two families implement it: per-frame models (FrameEncoderImpl, model/frame_encoder.h: the
// transform of Eq. 1 and the image models) and per-window models (SequenceDescriptorImpl,
// model/sequence_descriptor.h: smoothing, delta, SeqNet). The few places that need a family's
// own operations ask for it once (as_frame_encoder / as_sequence_descriptor): the objective
// that trains a model (train/objective.h), the evaluation that retrieves with it
// (eval/evaluate_model.h) and its export (model/export_model.h). An empty Model means "no
// model": the raw descriptors, L2-normalised, matched by sequence matching.

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>

#include <torch/torch.h>

#include "seqmatchnet/model/model_options.h"

namespace seqmatchnet {

// What a model reads of a traversal.
enum class ModelInput {
  kDescriptors,  // Traversal::descriptors [K, D] float32, one frame a row
  kPixels,       // Traversal::pixels [K, H, W, C] uint8 (or float on the 0..255 scale, augmented)
  kWindows,      // windows of descriptors [B, L, D] float32 (data/windows.h)
};

// How a model's outputs are compared.
enum class Matching {
  kSequenceMatching,   // per-frame embeddings, sequences compared by Eq. 3 / Eq. 4
  kWindowDescriptors,  // one descriptor per window, compared by the Euclidean distance
};

// What rebuilds a model before its parameters load: its kind and dimensions, and for image
// models their configuration and (a TorchScript backbone) the backbone file itself.
struct ModelRecord {
  ModelKind kind = ModelKind::kTransform;
  int64_t in_dim = 0;       // the descriptors' D; image models: values per frame (H * W * C)
  int64_t out_dim = 0;      // the output dimension
  int64_t kernel_size = 1;  // seqnet: the Conv1d's temporal width w; 1 for the other kinds
  std::string config_json;  // image models: {"cnn": {...}, "height", "width", ...}; "" otherwise
  std::string backbone;     // image_model: the TorchScript file's bytes; "" otherwise
};

class ModelImpl : public torch::nn::Module {
 public:
  ~ModelImpl() override = default;

  // input() rows -> [K, out_dim()] float32, L2-normalised along the last axis; differentiable.
  virtual torch::Tensor forward(const torch::Tensor& input) = 0;

  virtual ModelKind kind() const = 0;
  virtual ModelInput input() const = 0;
  // Window models are compared by their descriptors, except those that describe single frames
  // (SeqNet S1), which are matched like the transform.
  virtual Matching matching() const {
    return input() == ModelInput::kWindows ? Matching::kWindowDescriptors : Matching::kSequenceMatching;
  }
  virtual int64_t in_dim() const = 0;  // the descriptors' D; 0 for pixel models
  virtual int64_t out_dim() const = 0;
  virtual ModelRecord record() const = 0;
};

class Model : public torch::nn::ModuleHolder<ModelImpl> {
 public:
  Model(std::nullptr_t = nullptr) : ModuleHolder(nullptr) {}  // NOLINT: implicit, as ModuleHolder's
  Model(std::shared_ptr<ModelImpl> impl) : ModuleHolder(std::move(impl)) {}  // NOLINT
  // Any model's holder (SeqMatchTransform, FrameEncoder, SequenceDescriptor, ...) is a Model.
  template <class Impl, class = std::enable_if_t<std::is_base_of_v<ModelImpl, Impl>>>
  Model(const torch::nn::ModuleHolder<Impl>& holder)  // NOLINT
      : ModuleHolder(holder.is_empty() ? nullptr : std::shared_ptr<ModelImpl>(holder.ptr())) {}
};

// The name of `model`'s kind for messages, "raw descriptors" for an empty one.
std::string model_name(const Model& model);

}  // namespace seqmatchnet
