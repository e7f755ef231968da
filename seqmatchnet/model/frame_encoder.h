#pragma once
// What every trainable per-frame model is to the trainer, mining and evaluation: a module that
// maps rows of a traversal's frames to L2-normalised embeddings [K, D'].
//
// Two kinds of frames exist: descriptors [N, D] float (the transform of paper Eq. 1 reads these)
// and pixels [N, H, W, C] uint8 (the image models: model/cnn_encoder.h, model/backbone_encoder.h).
// An encoder says which it reads (input(), model/model.h), and frames_of() picks them from a
// traversal, so the code around a model never asks what kind of model it is:
//
//   const torch::Tensor frames = frames_of(traversal, encoder);      // descriptors or pixels
//   const torch::Tensor embedded = embed_frames(encoder, frames, device);  // [N, D'], no gradient
//
// FrameEncoder is the holder; a SeqMatchTransform (or any holder of a FrameEncoderImpl subclass)
// converts to it implicitly, and an empty holder means "no model": the raw descriptors, only
// L2-normalised. as_frame_encoder() gives a Model's per-frame view.

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/model/model.h"

namespace seqmatchnet {

class FrameEncoderImpl : public ModelImpl {
 public:
  ~FrameEncoderImpl() override = default;

  // Rows of frames (as frames_of gives them, any device) -> [K, out_dim()] float32,
  // L2-normalised along the last axis; differentiable.
  torch::Tensor forward(const torch::Tensor& frames) override = 0;

  ModelInput input() const override { return ModelInput::kDescriptors; }
  int64_t in_dim() const override { return 0; }

  // Frames per forward pass when embedding without gradient (embed_frames): image models bound
  // their activations' memory by it; the transform takes large chunks.
  int64_t inference_chunk() const { return inference_chunk_; }
  void set_inference_chunk(int64_t frames) { inference_chunk_ = frames > 0 ? frames : inference_chunk_; }

 protected:
  int64_t inference_chunk_ = 8192;
};

class FrameEncoder : public torch::nn::ModuleHolder<FrameEncoderImpl> {
 public:
  FrameEncoder(std::nullptr_t = nullptr) : ModuleHolder(nullptr) {}  // NOLINT: implicit, as ModuleHolder's
  FrameEncoder(std::shared_ptr<FrameEncoderImpl> impl) : ModuleHolder(std::move(impl)) {}  // NOLINT
  template <class Impl, class = std::enable_if_t<std::is_base_of_v<FrameEncoderImpl, Impl>>>
  FrameEncoder(const torch::nn::ModuleHolder<Impl>& holder)  // NOLINT: a SeqMatchTransform is an encoder
      : ModuleHolder(holder.is_empty() ? nullptr : std::shared_ptr<FrameEncoderImpl>(holder.ptr())) {}
};

// `model` as the per-frame model it is; empty for an empty model and for window models.
FrameEncoder as_frame_encoder(const Model& model);

// The frames `encoder` reads of `t`: its pixels for an image model, its descriptors otherwise
// (and for an empty encoder). UserError("<t.name>: model.kind cnn reads pixels, and this
// traversal has none (give data.<traversal>.pixels or images)") when an image model meets a
// traversal without pixels.
const torch::Tensor& frames_of(const Traversal& t, FrameEncoder encoder);

// t.pixels, or the UserError above for a model of kind `kind`.
const torch::Tensor& pixels_of(const Traversal& t, ModelKind kind);

// `encoder` over rows of `frames` [N, ...] in chunks of its inference_chunk(), without
// gradients, on `device`; an empty encoder only L2-normalises (descriptors). Returns [N, D'].
torch::Tensor embed_frames(FrameEncoder encoder, const torch::Tensor& frames, const torch::Device& device,
                           int64_t chunk = 8192);

// The same for a whole traversal: embed_frames(encoder, frames_of(t, encoder), device).
torch::Tensor embed_traversal_frames(FrameEncoder encoder, const Traversal& t, const torch::Device& device);

// The parameters an optimiser updates: those with requires_grad (an image model's frozen layers
// are not among them).
std::vector<torch::Tensor> trainable_parameters(const torch::nn::Module& module);

}  // namespace seqmatchnet
