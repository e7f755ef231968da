#include "seqmatchnet/match/online_localizer.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/velocity.h"

namespace seqmatchnet {

OnlineLocalizer::OnlineLocalizer(torch::Tensor map, const torch::Tensor& map_bounds, int64_t seq_len,
                                 const std::vector<double>& velocities)
    : map_(std::move(map)), seq_len_(seq_len) {
  if (seq_len_ < 1) throw UserError("seq_len: expected at least 1, got " + std::to_string(seq_len_));
  if (map_.dim() != 2 || map_.size(0) == 0) throw UserError("map: expected [N, D] descriptors with N > 0");
  check_velocities(velocities, "", "velocities");
  const int64_t n = map_.size(0);
  const auto device = map_.device();
  history_ = torch::empty({seq_len_, n}, map_.options());
  const torch::Tensor bounds = map_bounds.to(device, torch::kLong);
  const torch::Tensor frame = torch::arange(n, torch::TensorOptions().dtype(torch::kLong).device(device));
  const torch::Tensor start = bounds.select(1, 0), end = bounds.select(1, 1);
  for (int64_t w = 1; w <= seq_len_; ++w) {
    std::vector<Trail> trails;
    for (const SlopeWindow& slope : slope_windows(velocities, w)) {
      Trail trail;
      const int64_t back = slope.offsets.back();  // span - 1: the oldest frame's distance back from e
      for (int64_t l = 0; l < w; ++l) trail.shift.push_back(back - slope.offsets[static_cast<size_t>(w - 1 - l)]);
      // The window ending at e fits when e - back >= start; otherwise take the first end that
      // fits in the same sequence, start + back, which must still lie before the sequence's end.
      const torch::Tensor first_fit = start + back;
      trail.source = torch::maximum(frame, first_fit).clamp_max(n - 1);
      trail.no_fit = first_fit >= end;
      trails.push_back(std::move(trail));
    }
    trails_.push_back(std::move(trails));
  }
}

OnlineMatch OnlineLocalizer::localize(const torch::Tensor& frame, int64_t k) {
  const int64_t n = map_.size(0);
  if (frame.dim() != 1 || frame.size(0) != map_.size(1))
    throw UserError("query frame: expected a " + std::to_string(map_.size(1)) + "-D descriptor");
  const int64_t slot = seen_ % seq_len_;
  history_[slot].copy_(unit_distance_from_dot(torch::mv(map_, frame)));
  ++seen_;
  const int64_t w = std::min(seen_, seq_len_);
  const float inf = std::numeric_limits<float>::infinity();
  for (const Trail& trail : trails_[static_cast<size_t>(w - 1)]) {
    // Query frame t - l pairs with map frame e - shift[l]: shift each older row right by it.
    torch::Tensor sum = history_[slot].clone();
    for (int64_t l = 1; l < w; ++l) {
      const int64_t older = (slot - l + seq_len_) % seq_len_;
      const int64_t shift = std::min(trail.shift[static_cast<size_t>(l)], n);
      sum.slice(0, shift, n).add_(history_[older].slice(0, 0, n - shift));
    }
    sum.div_(static_cast<double>(w));
    torch::Tensor scores = sum.index_select(0, trail.source).masked_fill_(trail.no_fit, inf);
    scores_ = &trail == &trails_[static_cast<size_t>(w - 1)].front() ? scores : torch::minimum(scores_, scores);
  }
  const auto [distances, indices] = torch::topk(scores_, std::min(k, n), /*dim=*/0, /*largest=*/false, /*sorted=*/true);
  return {indices, distances, w};
}

}  // namespace seqmatchnet
