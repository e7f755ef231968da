#include "seqmatchnet/model/cnn_encoder.h"

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/model/pixel_input.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/runtime/bf16_autocast.h"

namespace seqmatchnet {

void CnnOptions::check(const std::string& prefix) const {
  require(!channels.empty(), prefix, "channels", "at least one stage, e.g. [32, 64, 128, 128]");
  for (int64_t c : channels) require(c >= 1, prefix, "channels", "channel counts >= 1, got " + std::to_string(c));
  require(kernel >= 1 && kernel % 2 == 1, prefix, "kernel", "an odd kernel side >= 1, got " + std::to_string(kernel));
  require(pool >= 1, prefix, "pool", "a max-pooling window >= 1 (1 = none), got " + std::to_string(pool));
  require(in_channels == 1 || in_channels == 3, prefix, "in_channels", "1 (grey) or 3 (RGB), got " + std::to_string(in_channels));
  for (const auto& [key, v] : {std::pair{"mean", &mean}, {"std", &std}}) {
    require(v->size() == 1 || static_cast<int64_t>(v->size()) == in_channels, prefix, key,
            "one value, or one per input channel (" + std::to_string(in_channels) + "), got " + std::to_string(v->size()));
  }
  for (double s : std) require(s > 0, prefix, "std", "positive values, got " + std::to_string(s));
  require(gem_p > 0, prefix, "gem_p", "an exponent > 0, got " + std::to_string(gem_p));
  require(clusters >= 1, prefix, "clusters", "at least one centre, got " + std::to_string(clusters));
}

CnnEncoderImpl::CnnEncoderImpl(const CnnOptions& options, int64_t height, int64_t width, int64_t out_dim)
    : options_(options), height_(height), width_(width), requested_out_dim_(out_dim) {
  int64_t in = options.in_channels, h = height, w = width;
  const auto stages = static_cast<int64_t>(options.channels.size());
  for (int64_t s = 0; s < stages; ++s) {
    const int64_t c = options.channels[static_cast<size_t>(s)];
    convs_.push_back(register_module(
        "conv" + std::to_string(s),
        torch::nn::Conv2d(torch::nn::Conv2dOptions(in, c, options.kernel).padding(options.kernel / 2))));
    in = c;
    if (s + 1 < stages && options.pool > 1) {
      h /= options.pool;
      w /= options.pool;
    }
  }
  if (h < 1 || w < 1) {
    throw UserError(fmt::format("model.cnn: frames of {}x{} are too small for {} poolings of {} (use fewer stages or "
                                "model.cnn.pool: 1)",
                                width, height, stages - 1, options.pool));
  }
  feature_height_ = h;
  feature_width_ = w;
  if (options.pooling == CnnPooling::kFlatten) {
    pooled_dim_ = in * h * w;
  } else if (options.pooling == CnnPooling::kGem) {
    pooled_dim_ = in;
    gem_p_ = register_parameter("gem_p", torch::full({1}, options.gem_p));
  } else {
    pooled_dim_ = in * options.clusters;
    vlad_assign_ = register_module("vlad_assign", torch::nn::Conv2d(torch::nn::Conv2dOptions(in, options.clusters, 1)));
    vlad_centres_ = register_parameter("vlad_centres", torch::rand({options.clusters, in}));
  }
  out_dim_ = pooled_dim_;
  if (out_dim > 0) {
    head_ = register_module("head", torch::nn::Linear(pooled_dim_, out_dim));
    out_dim_ = out_dim;
  }
  inference_chunk_ = 256;
}

torch::Tensor CnnEncoderImpl::forward(const torch::Tensor& frames) {
  if (frames.dim() == 4 && options_.pooling == CnnPooling::kFlatten && (frames.size(1) != height_ || frames.size(2) != width_)) {
    throw UserError(fmt::format("model.kind cnn: frames are {}x{}, this model was built for {}x{} (flatten pooling "
                                "needs one size; resize them with data.describe.size)",
                                frames.size(2), frames.size(1), width_, height_));
  }
  torch::Tensor x = pixels_to_nchw(frames, options_.in_channels, "model.kind cnn");
  x = options_.normalisation == CnnNormalisation::kStandardise ? standardise_images(x)
                                                               : normalise_channels(x, options_.mean, options_.std);
  return forward_normalised(x);
}

torch::Tensor CnnEncoderImpl::forward_normalised(const torch::Tensor& input) {
  torch::Tensor x = input;
  {
    // Under bf16 products the stages (the work) run through autocast: bf16 convolutions, and
    // ReLU and max-pooling of bf16 maps; the final pooling (flatten, GeM, NetVLAD with its 1x1
    // assignment convolution) and the norms see float32 features.
    const Bf16Autocast autocast(input.device().type());
    const auto stages = convs_.size();
    for (size_t s = 0; s < stages; ++s) {
      x = convs_[s]->forward(x);
      // In bf16 the feature maps are kept channels-last: LibTorch 1.13's bf16 max-pooling is a
      // scalar loop on NCHW maps (36% of a bf16 cnn training run's samples) and vectorised on
      // channels-last ones (~13x faster); oneDNN's convolutions then keep the layout. The values
      // are the same.
      if (s == 0 && autocast.on()) x = x.contiguous(at::MemoryFormat::ChannelsLast);
      if (s + 1 < stages) {
        x = torch::relu(x);
        if (options_.pool > 1) x = torch::max_pool2d(x, options_.pool);
      }
    }
  }
  x = x.to(torch::kFloat32);
  if (options_.pooling == CnnPooling::kFlatten) {
    x = x.flatten(1);
  } else if (options_.pooling == CnnPooling::kGem) {
    x = x.clamp_min(1e-6).pow(gem_p_.view({1, 1, 1, 1})).mean({2, 3}).pow(1.0 / gem_p_);
  } else {
    // NetVLAD: local descriptors L2-normalised, soft-assigned to the centres; per centre the sum
    // of assignment-weighted residuals, each L2-normalised (intra-normalisation), then flattened.
    const torch::Tensor local = l2_normalise(x.flatten(2).transpose(1, 2));             // [K, N, C]
    const torch::Tensor assign = torch::softmax(vlad_assign_->forward(x).flatten(2), 1);  // [K, clusters, N]
    const torch::Tensor vlad = torch::bmm(assign, local) - assign.sum(2, true) * vlad_centres_.unsqueeze(0);
    x = l2_normalise(vlad).flatten(1);
  }
  if (!head_.is_empty()) {
    const Bf16Autocast autocast(x.device().type());
    x = head_->forward(x).to(torch::kFloat32);
  }
  return l2_normalise(x);
}

}  // namespace seqmatchnet
