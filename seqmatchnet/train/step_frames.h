#pragma once
// How a training step sends its frames through the model: the distinct frames of its windows,
// augmented (image models, train.augment), in micro-batches of at most train.frames_per_pass
// frames.
//
// Micro-batches keep the exact one-pass gradient: every micro-batch is first embedded without
// gradient, the loss is taken on the concatenated embeddings, and when the backward pass reaches
// them each micro-batch is embedded again, with gradient, and back-propagated with its share of
// the embeddings' gradient (gradient checkpointing at the embedding). Memory is then one
// micro-batch's activations, at the cost of one more forward pass. So that the second pass
// computes what the first did, the model's buffers (batch norm's running statistics) and the CPU
// random generator (dropout) are put back, before each micro-batch's second pass, to what they
// were before its first, and to what the first pass left at the end.

#include <cstdint>

#include <torch/torch.h>

#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/train/augment.h"
#include "seqmatchnet/train/train_options.h"

namespace seqmatchnet {

struct StepFrames {
  int64_t frames_per_pass = 1024;     // train.frames_per_pass (image models only)
  const AugmentOptions* augment = nullptr;  // train.augment; null or all zero: none
  uint64_t seed = 0;                  // the experiment's seed and the epoch: augmentation's key
  int64_t epoch = 0;
};

// The embeddings [K, D'] of `frames` [K] (distinct int64 indices into `traversal_frames`, the
// traversal's descriptors or pixels as frames_of gives them) through `model`, differentiable.
// Descriptor models take the K rows in one pass (their activations are small).
torch::Tensor embed_step_frames(FrameEncoder model, const torch::Tensor& traversal_frames, const torch::Tensor& frames,
                                AugmentTraversal traversal, const StepFrames& step, const torch::Device& device);

// `model` over `inputs` [K, ...] (on the model's device) in micro-batches of `frames_per_pass`
// rows with the exact gradient, as described above; one pass when K <= frames_per_pass.
torch::Tensor embed_in_micro_batches(FrameEncoder model, const torch::Tensor& inputs, int64_t frames_per_pass);

}  // namespace seqmatchnet
