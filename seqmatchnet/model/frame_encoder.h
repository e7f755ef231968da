#pragma once
// What every trainable per-frame model is to the trainer, mining and evaluation: a module that
// maps rows of a traversal's frames to L2-normalised embeddings [K, D'].
//
// Two kinds of frames exist: descriptors [N, D] float (the transform of paper Eq. 1 reads these)
// and pixels [N, H, W, C] uint8 (the image models: model/cnn_encoder.h, model/backbone_encoder.h).
// An encoder says which it reads (input()), and frames_of() picks them from a traversal, so the
// code around a model never asks what kind of model it is:
//
//   const torch::Tensor frames = frames_of(traversal, encoder);      // descriptors or pixels
//   const torch::Tensor embedded = embed_frames(encoder, frames, device);  // [N, D'], no gradient
//
// FrameEncoder is the holder; a SeqMatchTransform (or any holder of a FrameEncoderImpl subclass)
// converts to it implicitly, and an empty holder means "no model": the raw descriptors, only
// L2-normalised.

#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/data/traversal.h"

namespace seqmatchnet {

// What an encoder reads of a traversal.
enum class FrameInput {
  kDescriptors,  // Traversal::descriptors [N, D] float32
  kPixels,       // Traversal::pixels [N, H, W, C] uint8 (or float on the 0..255 scale, augmented)
};

class FrameEncoderImpl : public torch::nn::Module {
 public:
  ~FrameEncoderImpl() override = default;

  // Rows of frames (as frames_of gives them, any device) -> [K, out_dim()] float32,
  // L2-normalised along the last axis; differentiable.
  virtual torch::Tensor forward(const torch::Tensor& frames) = 0;

  virtual FrameInput input() const { return FrameInput::kDescriptors; }
  virtual int64_t in_dim() const { return 0; }  // the descriptors' D; 0 for pixel models
  virtual int64_t out_dim() const = 0;
  // The model.kind this encoder is (transform, cnn, image_model): checkpoints and messages.
  virtual std::string kind_name() const = 0;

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

// The frames `encoder` reads of `t`: its pixels for an image model, its descriptors otherwise
// (and for an empty encoder). UserError("<t.name>: model.kind cnn reads pixels, and this
// traversal has none (give data.<traversal>.pixels or images)") when an image model meets a
// traversal without pixels.
const torch::Tensor& frames_of(const Traversal& t, FrameEncoder encoder);

// t.pixels, or the UserError above for a model of kind `kind`.
const torch::Tensor& pixels_of(const Traversal& t, const std::string& kind);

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
