#pragma once
// Pixels as image models take them: frames [K, H, W, C] (uint8, or float on the 0..255 scale
// after augmentation) to float [K, channels, H, W], with the channel conversions every image
// model needs. Grey from RGB uses OpenCV's weights (0.299 R + 0.587 G + 0.114 B), so frames
// decoded here and thumbnails made with OpenCV agree.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace seqmatchnet {

// frames [K, H, W, C] (C 1 or 3) -> float32 [K, channels, H, W] on the 0..255 scale; channels 1
// converts RGB to grey, channels 3 repeats grey. Throws UserError("<what>: expected pixels
// [K, H, W, C] with C 1 or 3, got [..]") otherwise.
torch::Tensor pixels_to_nchw(const torch::Tensor& frames, int64_t channels, const std::string& what);

// Each image [C, H, W] of x [K, C, H, W] to zero mean and unit std over all its values (an image
// without contrast becomes zeros).
torch::Tensor standardise_images(const torch::Tensor& x);

// (x - mean[c]) / std[c] per channel of x [K, C, H, W]; one value applies to every channel.
torch::Tensor normalise_channels(const torch::Tensor& x, const std::vector<double>& mean, const std::vector<double>& std);

}  // namespace seqmatchnet
