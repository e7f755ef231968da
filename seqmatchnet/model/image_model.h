#pragma once
// A TorchScript image model as a descriptor: any module a user exported from Python
// (torch.jit.script or torch.jit.trace of a NetVLAD, a ResNet with pooling, a DINOv2 wrapper)
// whose forward takes [B, 3, H, W] float32 images and returns [B, D] (or [B, D, 1, 1]) descriptors,
// run in float32 or under autocast to bfloat16.

#include <cstdint>
#include <string>

#include <torch/script.h>
#include <torch/torch.h>

#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

class ImageModel {
 public:
  // Loads `path` onto `device` in eval mode. `precision` (fp32 or bf16, resolved): bf16 runs the
  // forward under LibTorch's autocast (runtime/bf16_autocast.h), as torch.autocast would in
  // Python. Throws UserError naming the file when it is missing or not a TorchScript module.
  ImageModel(const std::string& path, const torch::Device& device, Precision precision);

  // Descriptors [B, D] float32 on the CPU of a [B, 3, H, W] batch (any device; moved to the
  // model's, channels-last where the model takes it: model/torchscript_forward.h), without
  // gradient. Throws UserError naming the model when its output is not a tensor of shape [B, D]
  // or [B, D, 1, 1], or is not finite; `what` names the batch's first frame for the message.
  torch::Tensor describe(const torch::Tensor& images, const std::string& what);

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  torch::Device device_;
  Precision precision_;
  bool channels_last_ = true;  // until the model refuses that layout
  torch::jit::Module module_;
};

}  // namespace seqmatchnet
