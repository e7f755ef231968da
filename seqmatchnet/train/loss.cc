#include "seqmatchnet/train/loss.h"

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/match/velocity.h"

#include <limits>

namespace seqmatchnet {

torch::Tensor triplet_margin_loss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                  const torch::Tensor& negatives, const torch::Tensor& pair_anchor,
                                  TripletMetric metric, double margin) {
  const auto distance = metric == TripletMetric::kSeqMatch ? sequence_distance : centre_frame_distance;
  const torch::Tensor d_ap = distance(anchor, positive);                              // [B]
  const torch::Tensor d_an = distance(anchor.index_select(0, pair_anchor), negatives);  // [P]
  return torch::relu(d_ap.index_select(0, pair_anchor) - d_an + margin).mean();
}

namespace {

// Embeds the distinct frames of `windows` [K, L] of `traversal` once (its descriptors or pixels,
// as the model reads them) and returns the embedded windows [K, L, D'].
torch::Tensor embed_windows(FrameEncoder model, const Traversal& traversal, AugmentTraversal which,
                            const torch::Tensor& windows, const StepFrames& step, const torch::Device& device) {
  const auto [distinct, position] = at::_unique(windows.flatten(), /*sorted=*/true, /*return_inverse=*/true);
  const torch::Tensor embedded = embed_step_frames(model, frames_of(traversal, model), distinct, which, step, device);
  return embedded.index_select(0, position.to(device)).view({windows.size(0), windows.size(1), -1});
}

}  // namespace

namespace {

// Anchor-to-reference distances [R] of `references` (positives then negatives) along every slope
// of `slopes`, the minimum over the slopes; anchors: [R, L, D'] the anchor of each reference.
torch::Tensor slope_distances(FrameEncoder model, const TrainingSet& set, const std::vector<int64_t>& references,
                              const torch::Tensor& anchors, const std::vector<SlopeWindow>& slopes,
                              const StepFrames& step, const torch::Device& device) {
  const torch::Tensor index = torch::tensor(references);
  const int64_t r = index.size(0), last = set.reference->size() - 1;
  std::vector<torch::Tensor> windows, fits;
  for (const SlopeWindow& slope : slopes) {
    const torch::Tensor starts = slope_window_starts(set.reference->seq_bounds, slope).index_select(0, index);
    fits.push_back(starts >= 0);
    windows.push_back((starts.clamp_min(0).unsqueeze(1) + torch::tensor(slope.offsets).unsqueeze(0)).clamp_max(last));
  }
  const auto count = static_cast<int64_t>(slopes.size());
  // One embedding of every frame any slope touches.
  const torch::Tensor refs =
      embed_windows(model, *set.reference, AugmentTraversal::kReference, torch::cat(windows), step, device)
          .view({count, r, set.seq_len, -1});
  const torch::Tensor no_fit = ~torch::stack(fits).to(device);                    // [S, R]
  const torch::Tensor d = sequence_distance(anchors.unsqueeze(0).expand_as(refs), refs);  // [S, R]
  return d.masked_fill(no_fit, std::numeric_limits<float>::infinity()).amin(0);
}

}  // namespace

torch::Tensor batch_loss(FrameEncoder model, const TrainingSet& set, const std::vector<Triplet>& batch,
                         TripletMetric metric, double margin, const torch::Device& device,
                         const std::vector<double>& velocities, const StepFrames& step) {
  std::vector<int64_t> queries, references, pair_anchor;
  for (size_t b = 0; b < batch.size(); ++b) {
    queries.push_back(batch[b].query);
    references.push_back(batch[b].positive);
  }
  for (size_t b = 0; b < batch.size(); ++b) {
    for (int64_t n : batch[b].negatives) {
      references.push_back(n);
      pair_anchor.push_back(static_cast<int64_t>(b));
    }
  }
  const int64_t batch_size = static_cast<int64_t>(batch.size());
  const torch::Tensor q_windows = window_frames(set.query_starts.index_select(0, torch::tensor(queries)), set.seq_len);
  const torch::Tensor r_windows =
      window_frames(set.reference_starts.index_select(0, torch::tensor(references)), set.seq_len);
  const torch::Tensor anchor = embed_windows(model, *set.query, AugmentTraversal::kQuery, q_windows, step, device);
  const std::vector<SlopeWindow> slopes = slope_windows(velocities, set.seq_len);
  if (metric == TripletMetric::kSeqMatch && !(slopes.size() == 1 && slopes[0].identity())) {
    const torch::Tensor pairs = torch::tensor(pair_anchor).to(device);
    const torch::Tensor anchors = torch::cat({anchor, anchor.index_select(0, pairs)});
    const torch::Tensor d = slope_distances(model, set, references, anchors, slopes, step, device);
    return torch::relu(d.slice(0, 0, batch_size).index_select(0, pairs) - d.slice(0, batch_size) + margin).mean();
  }
  const torch::Tensor refs = embed_windows(model, *set.reference, AugmentTraversal::kReference, r_windows, step, device);
  return triplet_margin_loss(anchor, refs.slice(0, 0, batch_size), refs.slice(0, batch_size),
                             torch::tensor(pair_anchor).to(device), metric, margin);
}

}  // namespace seqmatchnet
