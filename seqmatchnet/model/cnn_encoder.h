#pragma once
// The built-in image encoder (model.kind cnn): stages of convolution, ReLU and max-pooling over
// pixels, a final pooling (flatten, GeM or NetVLAD), an optional linear layer to model.out_dim,
// then L2 normalisation. Trained end to end with the sequence triplet loss from the frames
// themselves, where the transform only ever sees descriptors someone else computed.
//
//   frames [K, H, W, C] uint8 -> grey or RGB float [K, c, H, W] (model/pixel_input.h)
//     -> standardise (or mean/std) -> conv k x k, ReLU, max-pool ... conv k x k
//     -> pooling -> [linear] -> L2  =  [K, out_dim()]
//
// The layers are fixed by (CnnOptions, the frames' height and width, out_dim): a checkpoint stores
// those (record()) and rebuilds the same module (model/model_factory.h).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/model/cnn_options.h"
#include "seqmatchnet/model/frame_encoder.h"

namespace seqmatchnet {

class CnnEncoderImpl : public FrameEncoderImpl {
 public:
  // height, width: the frames' size (flatten pooling depends on it); out_dim 0: the pooled
  // dimension, no linear layer. UserError when the frames are too small for the stages' pooling.
  CnnEncoderImpl(const CnnOptions& options, int64_t height, int64_t width, int64_t out_dim);

  // frames [K, H, W, C] (uint8, or float 0..255) of this encoder's height and width.
  torch::Tensor forward(const torch::Tensor& frames) override;
  // The layers after input normalisation: x [K, in_channels, H, W] normalised -> [K, out_dim()].
  torch::Tensor forward_normalised(const torch::Tensor& x);

  ModelInput input() const override { return ModelInput::kPixels; }
  int64_t out_dim() const override { return out_dim_; }
  ModelKind kind() const override { return ModelKind::kCnn; }
  // in_dim: H * W * in_channels; config_json: {"cnn": model.cnn, "height", "width", "out_dim"}.
  ModelRecord record() const override;

  const CnnOptions& options() const { return options_; }
  int64_t height() const { return height_; }
  int64_t width() const { return width_; }
  int64_t requested_out_dim() const { return requested_out_dim_; }  // out_dim as given (0: no head)
  int64_t pooled_dim() const { return pooled_dim_; }
  int64_t feature_height() const { return feature_height_; }  // of the last feature map
  int64_t feature_width() const { return feature_width_; }

  const std::vector<torch::nn::Conv2d>& convs() const { return convs_; }
  torch::nn::Linear& head() { return head_; }    // empty without out_dim
  torch::Tensor& gem_p() { return gem_p_; }      // [1], gem pooling only
  torch::nn::Conv2d& vlad_assign() { return vlad_assign_; }  // netvlad only
  torch::Tensor& vlad_centres() { return vlad_centres_; }    // [clusters, C], netvlad only

 private:
  CnnOptions options_;
  int64_t height_, width_, requested_out_dim_;
  int64_t feature_height_ = 0, feature_width_ = 0, pooled_dim_ = 0, out_dim_ = 0;
  std::vector<torch::nn::Conv2d> convs_;
  torch::nn::Linear head_{nullptr};
  torch::Tensor gem_p_;
  torch::nn::Conv2d vlad_assign_{nullptr};
  torch::Tensor vlad_centres_;
};
TORCH_MODULE(CnnEncoder);

}  // namespace seqmatchnet
