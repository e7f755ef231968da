#include "seqmatchnet/match/sequence_distance.h"

#include <algorithm>
#include <limits>
#include <vector>

#include <ATen/Parallel.h>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/retrieval.h"

namespace seqmatchnet {

torch::Tensor sequence_distance(const torch::Tensor& a, const torch::Tensor& b) {
  return paired_distance(a, b).mean(-1);
}

torch::Tensor centre_frame_distance(const torch::Tensor& a, const torch::Tensor& b) {
  const int64_t centre = a.size(-2) / 2;
  return paired_distance(a.select(-2, centre), b.select(-2, centre));
}

namespace {

// I_L / L as a conv2d weight [1, 1, L, L].
torch::Tensor identity_kernel(int64_t seq_len, const torch::TensorOptions& options) {
  return (torch::eye(seq_len, options) / static_cast<double>(seq_len)).view({1, 1, seq_len, seq_len});
}

}  // namespace

torch::Tensor conv2d_identity_aggregate(const torch::Tensor& frame_distances, int64_t seq_len) {
  return torch::conv2d(frame_distances.unsqueeze(0).unsqueeze(0), identity_kernel(seq_len, frame_distances.options()))
      .squeeze(0)
      .squeeze(0);
}

torch::Tensor shifted_diagonal_aggregate(const torch::Tensor& frame_distances, int64_t seq_len) {
  const int64_t n = frame_distances.size(0) - seq_len + 1, m = frame_distances.size(1) - seq_len + 1;
  torch::Tensor out = frame_distances.slice(0, 0, n).slice(1, 0, m).clone();
  for (int64_t t = 1; t < seq_len; ++t) out.add_(frame_distances.slice(0, t, t + n).slice(1, t, t + m));
  return out.div_(static_cast<double>(seq_len));
}

namespace {

// Replaces -1 starts by 0 so they can be used as indices; returns the mask of valid ones.
torch::Tensor valid_and_clamped(const torch::Tensor& starts, torch::Tensor* clamped) {
  const torch::Tensor valid = starts >= 0;
  *clamped = starts.clamp_min(0);
  return valid;
}

}  // namespace

torch::Tensor slope_aggregate(const torch::Tensor& frame_distances, const SlopeWindow& window, Aggregation aggregation) {
  const auto seq_len = static_cast<int64_t>(window.offsets.size());
  if (window.identity()) {
    return aggregation == Aggregation::kConv2d ? conv2d_identity_aggregate(frame_distances, seq_len)
                                               : shifted_diagonal_aggregate(frame_distances, seq_len);
  }
  if (aggregation == Aggregation::kConv2d) {
    torch::Tensor kernel = torch::zeros({window.span, seq_len}, frame_distances.options());
    for (int64_t t = 0; t < seq_len; ++t) kernel[window.offsets[static_cast<size_t>(t)]][t] = 1.0;
    kernel.div_(static_cast<double>(seq_len));
    return torch::conv2d(frame_distances.unsqueeze(0).unsqueeze(0), kernel.view({1, 1, window.span, seq_len}))
        .squeeze(0)
        .squeeze(0);
  }
  const int64_t n = frame_distances.size(0) - window.span + 1, m = frame_distances.size(1) - seq_len + 1;
  torch::Tensor out = frame_distances.slice(0, 0, n).slice(1, 0, m).clone();
  for (int64_t t = 1; t < seq_len; ++t) {
    const int64_t o = window.offsets[static_cast<size_t>(t)];
    out.add_(frame_distances.slice(0, o, o + n).slice(1, t, t + m));
  }
  return out.div_(static_cast<double>(seq_len));
}

namespace {

std::vector<int64_t> to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kInt64).contiguous();
  return std::vector<int64_t>(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
}

// slope_aggregate of one slope, the gather of each row's and column's window and the +inf of
// frames without a window, in one pass over a block of frame distances, written straight into
// `out` (a [N, width] view with unit column stride): the tensor-op form of the same thing makes
// about a dozen passes over the block and two more block-sized temporaries.
// out[i, k] = 1/L sum_t frames[row_start[i] + offsets[t], col_start[k] + t]; +inf where a start
// is -1. Sums in the order of slope_aggregate (t = 0, 1, ..., then / L), so the numbers are
// bitwise the same.
void aggregate_windows_into(const torch::Tensor& frames, const std::vector<int64_t>& row_start,
                            const std::vector<int64_t>& col_start, const std::vector<int64_t>& offsets,
                            torch::Tensor& out) {
  const auto seq_len = static_cast<int64_t>(offsets.size());
  const float* d = frames.data_ptr<float>();
  const int64_t frame_cols = frames.size(1), window_cols = frame_cols - seq_len + 1;
  const int64_t width = out.size(1), out_stride = out.stride(0);
  float* o = out.data_ptr<float>();
  const float length = static_cast<float>(seq_len);
  const float inf = std::numeric_limits<float>::infinity();
  at::parallel_for(0, out.size(0), 16, [&](int64_t begin, int64_t end) {
    std::vector<float> sums(static_cast<size_t>(window_cols));  // one row of windows, kept in L1/L2
    for (int64_t i = begin; i < end; ++i) {
      float* row = o + i * out_stride;
      if (row_start[i] < 0) {
        std::fill(row, row + width, inf);
        continue;
      }
      const float* first = d + row_start[i] * frame_cols;
      std::copy(first, first + window_cols, sums.begin());
      for (int64_t t = 1; t < seq_len; ++t) {
        const float* shifted = first + offsets[static_cast<size_t>(t)] * frame_cols + t;
        for (int64_t b = 0; b < window_cols; ++b) sums[b] += shifted[b];
      }
      for (int64_t b = 0; b < window_cols; ++b) sums[b] /= length;
      for (int64_t k = 0; k < width; ++k) row[k] = col_start[k] < 0 ? inf : sums[col_start[k]];
    }
  });
}

// One slope of the matrix: its window and the reference window starts it places.
struct Slope {
  SlopeWindow window;
  torch::Tensor starts;  // [N] int64, -1 where the span does not fit
};

torch::Tensor slope_matrix(const torch::Tensor& reference, const torch::Tensor& query, const std::vector<Slope>& slopes,
                           const torch::Tensor& query_starts, int64_t seq_len, const SequenceMatrixOptions& options) {
  const torch::NoGradGuard no_grad;
  // m columns (one per query start), whose windows read query frames of [0, frames).
  const int64_t n = reference.size(0), m = query_starts.size(0), frames_total = query.size(0);
  const auto device = reference.device();
  const float inf = std::numeric_limits<float>::infinity();
  torch::Tensor q_starts;
  const torch::Tensor q_valid = valid_and_clamped(query_starts.to(torch::kCPU), &q_starts);
  // Per slope: the rows to gather (clamped into the slope's valid region) and, for the slopes
  // that do not fit every frame, the frames they do fit.
  std::vector<torch::Tensor> row_index, fits;
  for (const Slope& s : slopes) {
    torch::Tensor clamped;
    const torch::Tensor valid = valid_and_clamped(s.starts.to(device), &clamped);
    row_index.push_back(clamped.clamp_max(std::max<int64_t>(0, n - s.window.span)).unsqueeze(1));
    fits.push_back(valid);
  }
  torch::Tensor out = torch::empty({n, m}, reference.options());
  // One slope on the CPU (the paper's v = 1 above all): one pass per block (aggregate_windows_into).
  const bool fused = slopes.size() == 1 && options.aggregation == Aggregation::kShiftedDiagonal && device.is_cpu() &&
                     reference.scalar_type() == torch::kFloat32 && n >= slopes[0].window.span &&
                     frames_total >= seq_len;
  std::vector<int64_t> row_start, col_start;
  if (fused) {
    row_start = to_vector(slopes[0].starts);
    for (int64_t& s : row_start) s = s < 0 ? -1 : std::min(s, n - slopes[0].window.span);
    col_start = to_vector(query_starts);
  }
  // Columns per block: kQueryRowBlock (retrieval.h: the blocks do not depend on m, so a run of
  // columns starting at a multiple of it is computed in the whole matrix's blocks), or the largest
  // power of two within max_block_elements below it (which still tiles it); half as many with
  // several slopes, which hold two more block-sized temporaries (one slope's gathered windows and
  // the running minimum). The block and its temporaries stay well below the output's memory
  // (2 x 64 MiB at most with the default max_block_elements, against 900 MB for 15000 x 15000).
  const int64_t by_budget = options.max_block_elements / std::max<int64_t>(n, 1) - seq_len + 1;
  int64_t block = kQueryRowBlock;
  while (block > 1 && block > by_budget) block /= 2;
  if (slopes.size() > 1) block = std::max<int64_t>(1, block / 2);
  // Both sides prepared once (in bf16 through oneDNN: rounded and extended), not once per block; in
  // the fused path every block's frame distances go into the same storage.
  FrameDistanceBlocks frame_blocks(reference, query);
  for (int64_t j0 = 0; j0 < m; j0 += block) {
    const int64_t j1 = std::min(m, j0 + block);
    // Query frames the windows of columns [j0, j1) touch: starts are monotone within a sequence
    // but not across bounds, so take the min/max.
    const auto cols = q_starts.slice(0, j0, j1);
    const int64_t f0 = cols.min().item<int64_t>();
    const int64_t f1 = std::min(frames_total, cols.max().item<int64_t>() + seq_len);
    if (fused) {  // one block-sized temporary: the frame distances
      const torch::Tensor frames = frame_blocks.block(f0, f1, /*reuse_storage=*/true);
      std::vector<int64_t> block_start(col_start.begin() + j0, col_start.begin() + j1);
      for (int64_t& s : block_start) s = s < 0 ? -1 : std::min(s - f0, f1 - f0 - seq_len);
      torch::Tensor block_out = out.slice(1, j0, j1);
      aggregate_windows_into(frames, row_start, block_start, slopes[0].window.offsets, block_out);
      continue;
    }
    const torch::Tensor col_index = (cols - f0).clamp_max(f1 - f0 - seq_len).to(device).unsqueeze(0);
    torch::Tensor frames = frame_blocks.block(f0, f1);  // fresh: freed below, before the gather
    torch::Tensor best;
    for (size_t s = 0; s < slopes.size(); ++s) {
      if (slopes[s].window.span > n) continue;  // longer than the whole map: fits nowhere
      const torch::Tensor valid = slope_aggregate(frames, slopes[s].window, options.aggregation);
      // One slope: free the frames before the gather, so at most two block-sized temporaries
      // live at once and memory stays near the output's own size.
      if (slopes.size() == 1) frames = torch::Tensor();
      torch::Tensor windows = valid.index({row_index[s], col_index});
      if (slopes.size() > 1) windows.masked_fill_(~fits[s].unsqueeze(1), inf);
      best = best.defined() ? torch::minimum(best, windows) : windows;
    }
    if (best.defined()) {
      out.slice(1, j0, j1).copy_(best);
    } else {
      out.slice(1, j0, j1).fill_(inf);
    }
  }
  if (fused) return out;  // +inf is written with the values
  if (slopes.size() == 1) out.masked_fill_(~fits[0].unsqueeze(1), inf);
  out.masked_fill_(~q_valid.to(device).unsqueeze(0), inf);
  return out;
}

// out[i, k] = 1/L sum_t frames[starts[i] + offsets[t], where[k, t]]: the windows' mean frame
// distances by L gathers (the shifted path of sequence_distance_columns), +inf where !valid.
torch::Tensor gathered_window_means(const torch::Tensor& frames, const torch::Tensor& where, const torch::Tensor& starts,
                                    const torch::Tensor& valid, const std::vector<int64_t>& offsets) {
  const int64_t n = frames.size(0), k = where.size(0);
  const auto seq_len = static_cast<int64_t>(offsets.size());
  torch::Tensor out = torch::zeros({n, k}, frames.options());
  for (int64_t t = 0; t < seq_len; ++t) {
    const torch::Tensor rows = frames.index_select(0, (starts + offsets[static_cast<size_t>(t)]).clamp_max(n - 1));
    out.add_(rows.index_select(1, where.select(1, t)));
  }
  out.div_(static_cast<double>(seq_len));
  return out.masked_fill_(~valid.unsqueeze(1), std::numeric_limits<float>::infinity());
}

}  // namespace

torch::Tensor sequence_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query,
                                       const torch::Tensor& reference_starts, const torch::Tensor& query_starts,
                                       int64_t seq_len, const SequenceMatrixOptions& options) {
  return slope_matrix(reference, query, {{slope_window(1.0, seq_len), reference_starts}}, query_starts, seq_len,
                      options);
}

torch::Tensor velocity_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query,
                                       const torch::Tensor& reference_bounds, const torch::Tensor& query_starts,
                                       int64_t seq_len, const std::vector<double>& velocities,
                                       const SequenceMatrixOptions& options) {
  std::vector<Slope> slopes;
  for (SlopeWindow& w : slope_windows(velocities, seq_len)) {
    torch::Tensor starts = slope_window_starts(reference_bounds, w);
    slopes.push_back({std::move(w), std::move(starts)});
  }
  return slope_matrix(reference, query, slopes, query_starts, seq_len, options);
}

torch::Tensor sequence_distance_columns(const torch::Tensor& reference, const torch::Tensor& query,
                                        const torch::Tensor& reference_starts,
                                        const torch::Tensor& query_starts_subset, int64_t seq_len,
                                        Aggregation aggregation) {
  const torch::NoGradGuard no_grad;
  const auto device = reference.device();
  torch::Tensor ref_starts;
  const torch::Tensor ref_valid = valid_and_clamped(reference_starts.to(device), &ref_starts);
  const torch::Tensor q_frames = window_frames(query_starts_subset, seq_len).to(device);
  const auto [distinct, position] = at::_unique(q_frames.flatten(), /*sorted=*/true, /*return_inverse=*/true);
  const torch::Tensor frames = frame_distance_matrix(reference, query.index_select(0, distinct));  // [N, U]
  const torch::Tensor where = position.view_as(q_frames);                                       // [K, L]
  const int64_t n = reference.size(0), k = query_starts_subset.size(0);
  if (aggregation == Aggregation::kConv2d) {
    // strips[k, 0, r, t] = frame distance of reference frame r to frame t of query window k;
    // the identity kernel sums its diagonals: valid[k, a] = 1/L sum_t strips[k, 0, a + t, t].
    const torch::Tensor strips = frames.index_select(1, where.flatten()).view({n, k, seq_len}).permute({1, 0, 2});
    const torch::Tensor valid = torch::conv2d(strips.unsqueeze(1), identity_kernel(seq_len, frames.options()))
                                    .view({k, n - seq_len + 1});  // [K, N-L+1]
    torch::Tensor out = valid.index_select(1, ref_starts.clamp_max(n - seq_len)).t().contiguous();
    return out.masked_fill_(~ref_valid.unsqueeze(1), std::numeric_limits<float>::infinity());
  }
  return gathered_window_means(frames, where, ref_starts, ref_valid, slope_window(1.0, seq_len).offsets);
}

torch::Tensor velocity_distance_columns(const torch::Tensor& reference, const torch::Tensor& query,
                                        const torch::Tensor& reference_bounds,
                                        const torch::Tensor& query_starts_subset, int64_t seq_len,
                                        const std::vector<double>& velocities, Aggregation aggregation) {
  const std::vector<SlopeWindow> slopes = slope_windows(velocities, seq_len);
  const auto device = reference.device();
  if (slopes.size() == 1 && slopes[0].identity()) {
    return sequence_distance_columns(reference, query, window_starts(reference_bounds, seq_len).to(device),
                                     query_starts_subset, seq_len, aggregation);
  }
  const torch::NoGradGuard no_grad;
  const torch::Tensor q_frames = window_frames(query_starts_subset, seq_len).to(device);
  const auto [distinct, position] = at::_unique(q_frames.flatten(), /*sorted=*/true, /*return_inverse=*/true);
  const torch::Tensor frames = frame_distance_matrix(reference, query.index_select(0, distinct));  // [N, U]
  const torch::Tensor where = position.view_as(q_frames);                                       // [K, L]
  torch::Tensor best;
  for (const SlopeWindow& slope : slopes) {
    torch::Tensor starts;
    const torch::Tensor valid = valid_and_clamped(slope_window_starts(reference_bounds, slope).to(device), &starts);
    const torch::Tensor d = gathered_window_means(frames, where, starts, valid, slope.offsets);
    best = best.defined() ? torch::minimum(best, d) : d;
  }
  return best;
}

}  // namespace seqmatchnet
