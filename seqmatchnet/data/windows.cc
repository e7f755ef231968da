#include "seqmatchnet/data/windows.h"

namespace seqmatchnet {

torch::Tensor single_sequence_bounds(int64_t n) {
  return torch::tensor({int64_t{0}, n}, torch::kInt64).repeat({n, 1});
}

torch::Tensor window_starts(const torch::Tensor& seq_bounds, int64_t seq_len) {
  const int64_t n = seq_bounds.size(0);
  const torch::Tensor frame = torch::arange(n, torch::kInt64);
  const torch::Tensor lo = seq_bounds.select(1, 0);
  const torch::Tensor hi = seq_bounds.select(1, 1) - seq_len;
  torch::Tensor starts = torch::max(torch::min(frame - seq_len / 2, hi), lo);
  return starts.masked_fill(hi < lo, -1);
}

torch::Tensor centred_window_fits(const torch::Tensor& seq_bounds, int64_t seq_len) {
  const torch::Tensor frame = torch::arange(seq_bounds.size(0), torch::kInt64);
  const torch::Tensor first = frame - seq_len / 2;
  return (first >= seq_bounds.select(1, 0)) & (first + seq_len <= seq_bounds.select(1, 1));
}

torch::Tensor window_frames(const torch::Tensor& starts, int64_t seq_len) {
  return starts.unsqueeze(1) + torch::arange(seq_len, starts.options()).unsqueeze(0);
}

}  // namespace seqmatchnet
