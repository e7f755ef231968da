#include "seqmatchnet/train/augment.h"

#include <cmath>
#include <random>

#include "seqmatchnet/common/splitmix.h"

namespace seqmatchnet {

namespace {

double uniform(std::mt19937_64& rng, double low, double high) {
  return low + (high - low) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

// x [H, W, C] moved by (dy, dx), the edge rows and columns repeated into the gap.
torch::Tensor shifted(const torch::Tensor& x, int64_t dy, int64_t dx) {
  const int64_t h = x.size(0), w = x.size(1);
  const torch::Tensor rows = (torch::arange(h) - dy).clamp(0, h - 1);
  const torch::Tensor cols = (torch::arange(w) - dx).clamp(0, w - 1);
  return x.index_select(0, rows).index_select(1, cols);
}

}  // namespace

torch::Tensor augment_frames(const torch::Tensor& pixels, const torch::Tensor& frames, const AugmentOptions& o,
                             uint64_t seed, int64_t epoch, AugmentTraversal traversal) {
  torch::Tensor out = pixels.to(torch::kCPU, torch::kFloat32).contiguous();
  if (!o.enabled()) return out;
  const torch::Tensor ids = frames.to(torch::kCPU, torch::kInt64).contiguous();
  for (int64_t k = 0; k < out.size(0); ++k) {
    const uint64_t key =
        splitmix64(splitmix64(splitmix64(splitmix64(seed) ^ static_cast<uint64_t>(epoch)) ^ static_cast<uint64_t>(traversal)) ^
                   static_cast<uint64_t>(ids[k].item<int64_t>()));
    std::mt19937_64 rng(key);
    // Always three draws and two shifts in this order, whichever are enabled: a frame's jitter
    // does not depend on which other options are set.
    const double offset = uniform(rng, -o.brightness, o.brightness) * 255.0;
    const double factor = uniform(rng, 1.0 - o.contrast, 1.0 + o.contrast);
    const auto dy = static_cast<int64_t>(std::floor(uniform(rng, -static_cast<double>(o.shift), static_cast<double>(o.shift) + 1)));
    const auto dx = static_cast<int64_t>(std::floor(uniform(rng, -static_cast<double>(o.shift), static_cast<double>(o.shift) + 1)));
    torch::Tensor frame = out[k];
    const torch::Tensor mean = frame.mean();
    torch::Tensor changed = (frame - mean) * factor + mean + offset;
    if (dy != 0 || dx != 0) changed = shifted(changed, dy, dx);
    frame.copy_(changed);
  }
  return out;
}

}  // namespace seqmatchnet
