#pragma once
// Sequence matching distances: paper Eq. 3 (one pair of sequences) and Eq. 4 (all pairs, as a
// 2-D convolution of M_single with an L x L identity kernel).

#include <array>

#include <torch/torch.h>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/match/velocity.h"

namespace seqmatchnet {

// Paper Eq. 3: a, b [..., L, D] order-aligned sequences of L2-normalised descriptors.
// Returns [...] the mean over t of ||a_t - b_t|| (differentiable).
torch::Tensor sequence_distance(const torch::Tensor& a, const torch::Tensor& b);

// The single-frame variant ("centerOnly"): only the centre frames a[..., L/2, :], b[..., L/2, :].
torch::Tensor centre_frame_distance(const torch::Tensor& a, const torch::Tensor& b);

// Paper Eq. 4 on the valid region: frame_distances [N, M] -> [N-L+1, M-L+1] with
// out[a, b] = 1/L sum_t frame_distances[a+t, b+t], computed by torch::conv2d with the identity
// kernel I_L / L. Requires N, M >= L.
torch::Tensor conv2d_identity_aggregate(const torch::Tensor& frame_distances, int64_t seq_len);

// The same numbers as conv2d_identity_aggregate by L shifted slice additions (one pass over
// memory per t) instead of a convolution: the "shifted diagonal sum".
torch::Tensor shifted_diagonal_aggregate(const torch::Tensor& frame_distances, int64_t seq_len);

// How Eq. 4 sums the L aligned frame distances; both give the same numbers (tests/match).
enum class Aggregation {
  kShiftedDiagonal,  // default: L shifted slice additions, one pass over memory per t; far faster
                     // than conv2d on the CPU (`seqmatchnet bench` times both)
  kConv2d,           // the paper's formulation, torch::conv2d with I_L / L
};
constexpr std::array<Choice<Aggregation>, 2> choices(Aggregation) {
  return {{{Aggregation::kShiftedDiagonal, "shifted"}, {Aggregation::kConv2d, "conv2d"}}};
}

struct SequenceMatrixOptions {
  Aggregation aggregation = Aggregation::kShiftedDiagonal;

  // Largest single-frame block kept in memory at once, in elements (N_ref x block columns);
  // bounds memory for long routes. 2^24 floats = 64 MiB: the block and its few temporaries stay
  // well under half of a 15000 x 15000 output (900 MB), at no measurable cost in speed.
  int64_t max_block_elements = int64_t{1} << 24;
};

// The sequence distance matrix between every reference window and every query window.
// reference: [N, D], query: [M, D] L2-normalised rows. reference_starts: [N], query_starts: [M']
// int64 window starts (data/windows.h), -1 for frames without a window: one per query frame
// (M' = M), or those of a run of query frames (a worker's share of a distributed evaluation,
// whose windows may read any of the M frames). Returns [N, M'] float: out[i, j] = 1/L sum_t ||r_{s_i+t} - q_{s_j+t}||, i.e. Eq. 4 with the
// release's border behaviour (rows/columns near a bound take the nearest window that fits);
// +inf where either frame has no window. Computed in blocks of query columns (one batched
// product and one aggregation per block), so memory beyond the output stays bounded. On the
// CPU the shifted diagonal sums, the window gather and the +inf are one pass per block straight
// into the output (bitwise the same numbers as the tensor operations other devices use).
torch::Tensor sequence_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query,
                                       const torch::Tensor& reference_starts, const torch::Tensor& query_starts,
                                       int64_t seq_len, const SequenceMatrixOptions& options = {});

// Velocity-tolerant Eq. 4 (velocity.h): out[i, j] = min over the velocities' slopes of the mean
// frame distance along that slope between reference frame i's centred slope window and query
// window j; +inf where no slope fits i's sequence or j has no window. reference_bounds: [N, 2]
// int64 (the slopes' windows are placed within them). The single-frame block is computed once
// per block of columns and aggregated once per distinct slope, so the cost is the frame
// distances plus one Eq. 4 aggregation, gather and minimum per slope. With velocities [1.0] this
// is sequence_distance_matrix(..., window_starts(reference_bounds, L), ...), bit for bit.
torch::Tensor velocity_distance_matrix(const torch::Tensor& reference, const torch::Tensor& query,
                                       const torch::Tensor& reference_bounds, const torch::Tensor& query_starts,
                                       int64_t seq_len, const std::vector<double>& velocities,
                                       const SequenceMatrixOptions& options = {});

// One slope's aggregation on the valid region: frame_distances [N, M] -> [N-span+1, M-L+1] with
// out[a, b] = 1/L sum_t frame_distances[a + offsets[t], b + t]; shifted slice additions or a
// conv2d with the [span, L] slope kernel. For an identity window these are
// shifted_diagonal_aggregate / conv2d_identity_aggregate themselves. Requires N >= span, M >= L.
torch::Tensor slope_aggregate(const torch::Tensor& frame_distances, const SlopeWindow& window, Aggregation aggregation);

// The same numbers for an arbitrary subset of query windows (e.g. the queries mined at one cache
// refresh), without the full matrix: one product of all reference frames with the distinct query
// frames the subset needs, then either L shifted gathers (kShiftedDiagonal), or, for kConv2d,
// the K windows' [N, L] frame-distance strips stacked as a batch and convolved with I_L / L.
// query_starts_subset: [K] int64 (all >= 0). Returns [N, K].
torch::Tensor sequence_distance_columns(const torch::Tensor& reference, const torch::Tensor& query,
                                        const torch::Tensor& reference_starts,
                                        const torch::Tensor& query_starts_subset, int64_t seq_len,
                                        Aggregation aggregation = Aggregation::kShiftedDiagonal);

// velocity_distance_matrix's numbers for a subset of query windows (mining with
// train.velocities): per distinct slope, L gathers of the subset's frame distances along the
// slope, then the minimum. reference_bounds: [N, 2]. With [1.0] this is
// sequence_distance_columns(..., window_starts(reference_bounds, L), ...) itself; otherwise the
// gathers serve both aggregations (they compute the same numbers).
torch::Tensor velocity_distance_columns(const torch::Tensor& reference, const torch::Tensor& query,
                                        const torch::Tensor& reference_bounds,
                                        const torch::Tensor& query_starts_subset, int64_t seq_len,
                                        const std::vector<double>& velocities,
                                        Aggregation aggregation = Aggregation::kShiftedDiagonal);

}  // namespace seqmatchnet
