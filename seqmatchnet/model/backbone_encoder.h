#pragma once
// A TorchScript backbone fine-tuned with the sequence loss (model.kind image_model): any module
// a user saved from Python (torch.jit.script / torch.jit.trace of a ResNet, a NetVLAD, a DINOv2
// wrapper) whose forward takes [B, 3, H, W] RGB images normalised as `describe --model` feeds
// them, and returns [B, D] (or [B, D, 1, 1]).
//
// Its parameters and buffers are registered with this module (names with "." as "__"), so the
// optimiser, checkpoints, data-parallel gradient sums and .to(device) treat them as any other;
// the tensors are the TorchScript module's own, so what training changes is what its forward
// reads. train()/eval() reach the TorchScript module (batch norm, dropout). Parameters under a
// `freeze` prefix get requires_grad false. An optional linear head maps D to out_dim.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/script.h>
#include <torch/torch.h>

#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

struct BackboneOptions {
  std::vector<std::string> freeze;  // dotted name prefixes of parameters kept fixed
  ImageHead head = ImageHead::kNone;
  int64_t out_dim = 0;              // head linear: 0 = the backbone's D
  std::vector<double> mean = {0.485, 0.456, 0.406};  // of the RGB input in [0, 1]
  std::vector<double> std = {0.229, 0.224, 0.225};
};

class BackboneEncoderImpl : public FrameEncoderImpl {
 public:
  // `bytes`: the TorchScript file's contents (a checkpoint keeps them, so it needs no other
  // file); `name` names it in messages. `sample` [1, H, W, C] pixels: one forward pass finds D
  // and checks the output's shape. UserError naming the file for a module that does not load,
  // a freeze prefix that names no parameter, or an output that is not [B, D] / [B, D, 1, 1].
  BackboneEncoderImpl(const std::string& bytes, const std::string& name, const BackboneOptions& options,
                      const torch::Tensor& sample);

  torch::Tensor forward(const torch::Tensor& frames) override;
  // The backbone and head on a normalised input [K, 3, H, W].
  torch::Tensor forward_normalised(const torch::Tensor& x);

  ModelInput input() const override { return ModelInput::kPixels; }
  int64_t out_dim() const override { return out_dim_; }
  ModelKind kind() const override { return ModelKind::kImageModel; }
  // in_dim: H * W * 3; config_json: the options, the sample's size and the file's name;
  // backbone: the file's bytes.
  ModelRecord record() const override;
  void train(bool on = true) override;

  const std::string& bytes() const { return bytes_; }
  const std::string& name() const { return name_; }
  const BackboneOptions& options() const { return options_; }
  int64_t backbone_dim() const { return backbone_dim_; }
  torch::jit::Module& backbone() { return backbone_; }
  torch::nn::Linear& head() { return head_; }  // empty for head none
  int64_t frozen_parameters() const { return frozen_; }
  int64_t height() const { return height_; }  // of the sample frame it was built for
  int64_t width() const { return width_; }

 private:
  torch::Tensor run_backbone(const torch::Tensor& x);

  std::string bytes_, name_;
  BackboneOptions options_;
  torch::jit::Module backbone_;
  torch::nn::Linear head_{nullptr};
  int64_t backbone_dim_ = 0, out_dim_ = 0, frozen_ = 0, height_ = 0, width_ = 0;
  bool channels_last_ = true;  // whether the backbone takes channels-last images (bf16 passes use them)
};
TORCH_MODULE(BackboneEncoder);

// The contents of `path` for BackboneEncoderImpl; UserError("<path>: image model not found ...").
std::string read_backbone_file(const std::string& path);

}  // namespace seqmatchnet
