#pragma once
// One forward pass of a user's TorchScript image model on channels-last images where the model
// takes them. oneDNN keeps that layout through the convolutions and LibTorch 1.13 max-pools it
// vectorised (NCHW maps are pooled in a scalar loop; docs/performance.md has the measurements).
// A model that flattens its feature maps with `.view(B, -1)` refuses
// channels-last strides; it then gets its images as they are, from that pass on.
//
//   bool channels_last = true;  // kept with the module
//   c10::IValue out = forward_channels_last_or_as_is(module, images, channels_last);

#include <torch/script.h>
#include <torch/torch.h>

namespace seqmatchnet {

// module.forward on `x` [B, C, H, W] laid out channels-last while `channels_last` is true; when
// that pass throws, `channels_last` becomes false and the pass runs again on `x` as it is (whose
// error, if any, propagates). A model in training mode should be tried in eval mode first (its
// constructor's probe): a failed pass may have updated its batch-norm statistics.
c10::IValue forward_channels_last_or_as_is(torch::jit::Module& module, const torch::Tensor& x, bool& channels_last);

}  // namespace seqmatchnet
