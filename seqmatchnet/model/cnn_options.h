#pragma once
// The `model.cnn` section: the layers of the built-in image encoder (model/cnn_encoder.h).
//
// Defaults are a four-stage CNN that works on 64x32 grey thumbnails (the shared Nordland frames):
// 3x3 convolutions with 32-64-128-128 channels, ReLU between them, 2x2 max-pooling after each
// stage but the last, per-image standardised grey input, the last feature map flattened
// (8 x 4 x 128 = 4096-D) and L2-normalised. docs/image-models.md says how they were chosen.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/config/choice.h"

namespace seqmatchnet {

// How pixels (0..255) are normalised before the first convolution.
enum class CnnNormalisation {
  kStandardise,  // each image to zero mean and unit std over all its pixels (robust to exposure)
  kMeanStd,      // (x - mean) / std per channel, with model.cnn.mean and model.cnn.std
};
constexpr std::array<Choice<CnnNormalisation>, 2> choices(CnnNormalisation) {
  return {{{CnnNormalisation::kStandardise, "standardise"}, {CnnNormalisation::kMeanStd, "mean_std"}}};
}

// How the last feature map [C, h, w] becomes one vector.
enum class CnnPooling {
  kFlatten,  // all C * h * w values (keeps the layout: a place's structure; needs fixed image sizes)
  kGem,      // generalised mean over positions, (mean x^p)^(1/p) per channel: C values, any size
  kNetVlad,  // NetVLAD: soft-assigned residuals to `clusters` learnt centres: clusters * C values
};
constexpr std::array<Choice<CnnPooling>, 3> choices(CnnPooling) {
  return {{{CnnPooling::kFlatten, "flatten"}, {CnnPooling::kGem, "gem"}, {CnnPooling::kNetVlad, "netvlad"}}};
}

struct CnnOptions {
  std::vector<int64_t> channels = {32, 64, 128, 128};  // output channels of each stage's convolution
  int64_t kernel = 3;            // odd convolution side; padding keeps the size ("same")
  int64_t pool = 2;              // max-pooling window and stride after every stage but the last; 1 = none
  int64_t in_channels = 1;       // 1: grey (RGB frames converted, OpenCV's weights); 3: RGB (grey repeated)
  CnnNormalisation normalisation = CnnNormalisation::kStandardise;  // standardise | mean_std
  std::vector<double> mean = {127.5};  // mean_std: per input channel on the 0..255 scale (one value: all)
  std::vector<double> std = {64.0};
  CnnPooling pooling = CnnPooling::kFlatten;  // flatten | gem | netvlad
  double gem_p = 3.0;            // gem: the exponent p (learnt from this start)
  int64_t clusters = 16;         // netvlad: the number of centres

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("channels", channels);
    v("kernel", kernel);
    v("pool", pool);
    v("in_channels", in_channels);
    v("normalisation", normalisation);
    v("mean", mean);
    v("std", std);
    v("pooling", pooling);
    v("gem_p", gem_p);
    v("clusters", clusters);
  }
  // UserError("<prefix>.<key>: expected ...") for no stages, a channel count < 1, an even or
  // non-positive kernel, pool < 1, in_channels other than 1 or 3, mean / std of another length
  // than 1 or in_channels (std > 0), gem_p <= 0, clusters < 1.
  void check(const std::string& prefix) const;
};

}  // namespace seqmatchnet
