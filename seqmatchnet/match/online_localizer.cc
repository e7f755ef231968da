#include "seqmatchnet/match/online_localizer.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/match/frame_distance.h"

namespace seqmatchnet {

OnlineLocalizer::OnlineLocalizer(torch::Tensor map, const torch::Tensor& map_bounds, int64_t seq_len)
    : map_(std::move(map)), seq_len_(seq_len) {
  if (seq_len_ < 1) throw UserError("seq_len: expected at least 1, got " + std::to_string(seq_len_));
  if (map_.dim() != 2 || map_.size(0) == 0) throw UserError("map: expected [N, D] descriptors with N > 0");
  const int64_t n = map_.size(0);
  const auto device = map_.device();
  history_ = torch::empty({seq_len_, n}, map_.options());
  const torch::Tensor bounds = map_bounds.to(device, torch::kLong);
  const torch::Tensor frame = torch::arange(n, torch::TensorOptions().dtype(torch::kLong).device(device));
  const torch::Tensor start = bounds.select(1, 0), end = bounds.select(1, 1);
  for (int64_t w = 1; w <= seq_len_; ++w) {
    // The window ending at e fits when e - w + 1 >= start; otherwise take the first end that
    // fits in the same sequence, start + w - 1, which must still lie before the sequence's end.
    const torch::Tensor first_fit = start + (w - 1);
    sources_.push_back(torch::maximum(frame, first_fit).clamp_max(n - 1));
    no_fit_.push_back(first_fit >= end);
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
  // Query frame t - l pairs with map frame e - l: shift each older row right by its age.
  torch::Tensor sum = history_[slot].clone();
  for (int64_t l = 1; l < w; ++l) {
    const int64_t older = (slot - l + seq_len_) % seq_len_;
    sum.slice(0, l, n).add_(history_[older].slice(0, 0, n - l));
  }
  sum.div_(static_cast<double>(w));
  scores_ = sum.index_select(0, sources_[w - 1]).masked_fill_(no_fit_[w - 1], std::numeric_limits<float>::infinity());
  const auto [distances, indices] = torch::topk(scores_, std::min(k, n), /*dim=*/0, /*largest=*/false, /*sorted=*/true);
  return {indices, distances, w};
}

}  // namespace seqmatchnet
