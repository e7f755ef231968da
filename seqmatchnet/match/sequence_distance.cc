#include "seqmatchnet/match/sequence_distance.h"

#include <algorithm>
#include <limits>
#include <vector>

#include <ATen/Parallel.h>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"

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

std::vector<int64_t> to_vector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kInt64).contiguous();
  return std::vector<int64_t>(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
}

// shifted_diagonal_aggregate, the gather of each row's and column's window and the +inf of
// frames without a window, in one pass over a block of frame distances, written straight into
// `out` (a [N, width] view with unit column stride): the tensor-op form of the same thing makes
// about a dozen passes over the block and two more block-sized temporaries.
// out[i, k] = 1/L sum_t frames[row_start[i] + t, col_start[k] + t]; +inf where a start is -1.
// Sums in the order of shifted_diagonal_aggregate (t = 0, 1, ..., then / L), so the numbers
// are bitwise the same.
void aggregate_windows_into(const torch::Tensor& frames, const std::vector<int64_t>& row_start,
                            const std::vector<int64_t>& col_start, int64_t seq_len, torch::Tensor& out) {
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
        const float* shifted = first + t * frame_cols + t;
        for (int64_t b = 0; b < window_cols; ++b) sums[b] += shifted[b];
      }
      for (int64_t b = 0; b < window_cols; ++b) sums[b] /= length;
      for (int64_t k = 0; k < width; ++k) row[k] = col_start[k] < 0 ? inf : sums[col_start[k]];
    }
  });
}

}  // namespace

torch::Tensor sequence_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query,
                                       const torch::Tensor& reference_starts, const torch::Tensor& query_starts,
                                       int64_t seq_len, const SequenceMatrixOptions& options) {
  const torch::NoGradGuard no_grad;
  const int64_t n = reference.size(0), m = query.size(0);
  const auto device = reference.device();
  torch::Tensor ref_starts, q_starts;
  const torch::Tensor ref_valid = valid_and_clamped(reference_starts.to(device), &ref_starts);
  const torch::Tensor q_valid = valid_and_clamped(query_starts.to(torch::kCPU), &q_starts);
  torch::Tensor out = torch::empty({n, m}, reference.options());
  // On the CPU the aggregation is one pass per block (aggregate_windows_into).
  const bool fused = options.aggregation == Aggregation::kShiftedDiagonal && device.is_cpu() &&
                     reference.scalar_type() == torch::kFloat32 && n >= seq_len && m >= seq_len;
  std::vector<int64_t> row_start, col_start;
  if (fused) {
    row_start = to_vector(reference_starts);
    for (int64_t& s : row_start) s = s < 0 ? -1 : std::min(s, n - seq_len);
    col_start = to_vector(query_starts);
  }
  // Columns per block: within max_block_elements, and at most an eighth of the output (but not
  // below 256 columns, where the products would get inefficient), so that the two block-sized
  // temporaries below add at most a quarter of the output's memory.
  const int64_t by_budget = options.max_block_elements / std::max<int64_t>(n, 1) - seq_len + 1;
  const int64_t block = std::max<int64_t>(1, std::min(by_budget, std::max<int64_t>(256, (m + 7) / 8)));
  for (int64_t j0 = 0; j0 < m; j0 += block) {
    const int64_t j1 = std::min(m, j0 + block);
    // Query frames the windows of columns [j0, j1) touch: starts are monotone within a sequence
    // but not across bounds, so take the min/max.
    const auto cols = q_starts.slice(0, j0, j1);
    const int64_t f0 = cols.min().item<int64_t>();
    const int64_t f1 = std::min(m, cols.max().item<int64_t>() + seq_len);
    if (fused) {  // one block-sized temporary: the frame distances
      const torch::Tensor frames = frame_distance_matrix(reference, query.slice(0, f0, f1)).contiguous();
      std::vector<int64_t> block_start(col_start.begin() + j0, col_start.begin() + j1);
      for (int64_t& s : block_start) s = s < 0 ? -1 : std::min(s - f0, f1 - f0 - seq_len);
      torch::Tensor block = out.slice(1, j0, j1);
      aggregate_windows_into(frames, row_start, block_start, seq_len, block);
      continue;
    }
    // At most two block-sized temporaries live at once (frames and their aggregate, then the
    // aggregate and its gathered windows), so memory stays near the output's own size.
    const torch::Tensor valid = [&] {
      const torch::Tensor frames = frame_distance_matrix(reference, query.slice(0, f0, f1));
      return options.aggregation == Aggregation::kConv2d ? conv2d_identity_aggregate(frames, seq_len)
                                                         : shifted_diagonal_aggregate(frames, seq_len);
    }();  // [N-L+1, F-L+1]
    const torch::Tensor row_index = ref_starts.clamp_max(n - seq_len).unsqueeze(1);
    const torch::Tensor col_index = (cols - f0).clamp_max(f1 - f0 - seq_len).to(device).unsqueeze(0);
    out.slice(1, j0, j1).copy_(valid.index({row_index, col_index}));
  }
  if (fused) return out;  // +inf is written with the values
  const float inf = std::numeric_limits<float>::infinity();
  out.masked_fill_(~ref_valid.unsqueeze(1), inf);
  out.masked_fill_(~q_valid.to(device).unsqueeze(0), inf);
  return out;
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
  torch::Tensor out = torch::zeros({n, k}, reference.options());
  for (int64_t t = 0; t < seq_len; ++t) {
    const torch::Tensor rows = frames.index_select(0, (ref_starts + t).clamp_max(reference.size(0) - 1));
    out.add_(rows.index_select(1, where.select(1, t)));
  }
  out.div_(static_cast<double>(seq_len));
  return out.masked_fill_(~ref_valid.unsqueeze(1), std::numeric_limits<float>::infinity());
}

}  // namespace seqmatchnet
