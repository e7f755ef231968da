#pragma once
// A TorchScript image model as a descriptor: any module a user exported from Python
// (torch.jit.script or torch.jit.trace of a NetVLAD, a ResNet with pooling, a DINOv2 wrapper)
// whose forward takes [B, 3, H, W] float32 images and returns [B, D] (or [B, D, 1, 1]) descriptors.

#include <cstdint>
#include <string>

#include <torch/script.h>
#include <torch/torch.h>

namespace seqmatchnet {

class ImageModel {
 public:
  // Loads `path` onto `device` in eval mode. Throws UserError naming the file when it is missing
  // or not a TorchScript module.
  ImageModel(const std::string& path, const torch::Device& device);

  // Descriptors [B, D] float32 on the CPU of a [B, 3, H, W] batch (any device; moved to the
  // model's), without gradient. Throws UserError naming the model when its output is not a
  // tensor of shape [B, D] or [B, D, 1, 1], or is not finite; `what` names the batch's first
  // frame for the message.
  torch::Tensor describe(const torch::Tensor& images, const std::string& what);

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  torch::Device device_;
  torch::jit::Module module_;
};

}  // namespace seqmatchnet
