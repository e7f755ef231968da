#include "seqmatchnet/match/velocity.h"

#include <cmath>

#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/data/windows.h"

namespace seqmatchnet {

bool SlopeWindow::identity() const {
  for (size_t t = 0; t < offsets.size(); ++t) {
    if (offsets[t] != static_cast<int64_t>(t)) return false;
  }
  return true;
}

SlopeWindow slope_window(double velocity, int64_t seq_len) {
  SlopeWindow w;
  w.velocity = velocity;
  for (int64_t t = 0; t < seq_len; ++t) w.offsets.push_back(std::llround(velocity * static_cast<double>(t)));
  w.span = w.offsets.back() + 1;
  w.lead = w.offsets[static_cast<size_t>(seq_len / 2)];
  return w;
}

std::vector<SlopeWindow> slope_windows(const std::vector<double>& velocities, int64_t seq_len) {
  std::vector<SlopeWindow> out;
  for (double v : velocities) {
    SlopeWindow w = slope_window(v, seq_len);
    bool seen = false;
    for (const SlopeWindow& o : out) seen = seen || o.offsets == w.offsets;
    if (!seen) out.push_back(std::move(w));
  }
  return out;
}

torch::Tensor slope_window_starts(const torch::Tensor& seq_bounds, const SlopeWindow& window) {
  if (window.identity()) return window_starts(seq_bounds, static_cast<int64_t>(window.offsets.size()));
  const torch::Tensor bounds = seq_bounds.to(torch::kCPU, torch::kInt64);
  const torch::Tensor frame = torch::arange(bounds.size(0), torch::kInt64);
  const torch::Tensor lo = bounds.select(1, 0);
  const torch::Tensor hi = bounds.select(1, 1) - window.span;
  const torch::Tensor starts = torch::max(torch::min(frame - window.lead, hi), lo);
  return starts.masked_fill(hi < lo, -1);
}

void check_velocities(const std::vector<double>& velocities, const std::string& prefix, const std::string& key) {
  require(!velocities.empty(), prefix, key, "a non-empty list of velocities > 0 (reference frames per query frame)");
  for (double v : velocities) {
    require(std::isfinite(v) && v > 0, prefix, key,
            "finite velocities > 0 (reference frames per query frame), got " + std::to_string(v));
  }
}

}  // namespace seqmatchnet
