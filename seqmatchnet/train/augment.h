#pragma once
// train.augment: brightness/contrast jitter and small shifts of training frames, drawn per frame
// from a key of (seed, epoch, traversal, frame) so that the same frame of the same epoch is
// always changed the same way (resume is exact, and every rank of a data-parallel job agrees).

#include <cstdint>

#include <torch/torch.h>

#include "seqmatchnet/train/train_options.h"

namespace seqmatchnet {

// Which traversal a frame index belongs to, in the key.
enum class AugmentTraversal : uint64_t { kReference = 1, kQuery = 2 };

// pixels [K, H, W, C] (uint8) of the frames `frames` [K] (int64 indices into their traversal) ->
// float32 [K, H, W, C] on the 0..255 scale (not clipped: the models normalise it anyway), each
// frame with its own brightness offset, contrast factor around its mean, and shift (edges
// repeated). Returns the pixels as float unchanged when `options` is all zero.
torch::Tensor augment_frames(const torch::Tensor& pixels, const torch::Tensor& frames, const AugmentOptions& options,
                             uint64_t seed, int64_t epoch, AugmentTraversal traversal);

}  // namespace seqmatchnet
