#include "seqmatchnet/model/pixel_input.h"

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

torch::Tensor pixels_to_nchw(const torch::Tensor& frames, int64_t channels, const std::string& what) {
  if (frames.dim() != 4 || (frames.size(3) != 1 && frames.size(3) != 3)) {
    throw UserError(fmt::format("{}: expected pixels [K, H, W, C] with C 1 or 3, got [{}]", what, fmt::join(frames.sizes(), ", ")));
  }
  torch::Tensor x = frames.to(torch::kFloat32).permute({0, 3, 1, 2});  // [K, C, H, W]
  if (x.size(1) == channels) return x.contiguous();
  if (channels == 1) {
    const torch::Tensor weights = torch::tensor({0.299f, 0.587f, 0.114f}, x.options()).view({1, 3, 1, 1});
    return (x * weights).sum(1, /*keepdim=*/true);
  }
  return x.expand({x.size(0), 3, x.size(2), x.size(3)}).contiguous();
}

torch::Tensor standardise_images(const torch::Tensor& x) {
  const torch::Tensor flat = x.flatten(1);
  const torch::Tensor mean = flat.mean(1, /*keepdim=*/true);
  const torch::Tensor centred = flat - mean;
  const torch::Tensor std = centred.pow(2).mean(1, /*keepdim=*/true).sqrt();
  return (centred / (std + 1e-6)).view_as(x);
}

torch::Tensor normalise_channels(const torch::Tensor& x, const std::vector<double>& mean, const std::vector<double>& std) {
  const auto per_channel = [&](const std::vector<double>& v) {
    std::vector<float> values(static_cast<size_t>(x.size(1)));
    for (size_t c = 0; c < values.size(); ++c) values[c] = static_cast<float>(v.size() == 1 ? v[0] : v[c]);
    return torch::tensor(values, x.options()).view({1, x.size(1), 1, 1});
  };
  return (x - per_channel(mean)) / per_channel(std);
}

}  // namespace seqmatchnet
