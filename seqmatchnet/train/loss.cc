#include "seqmatchnet/train/loss.h"

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/sequence_distance.h"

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

// Embeds the distinct frames of `windows` [K, L] of traversal descriptors [N, D] once and
// returns the embedded windows [K, L, D'].
torch::Tensor embed_windows(SeqMatchTransform model, const torch::Tensor& descriptors, const torch::Tensor& windows,
                            const torch::Device& device) {
  const auto [distinct, position] = at::_unique(windows.flatten(), /*sorted=*/true, /*return_inverse=*/true);
  const torch::Tensor embedded = model->forward(descriptors.index_select(0, distinct).to(device));
  return embedded.index_select(0, position.to(device)).view({windows.size(0), windows.size(1), -1});
}

}  // namespace

torch::Tensor batch_loss(SeqMatchTransform model, const TrainingSet& set, const std::vector<Triplet>& batch,
                         TripletMetric metric, double margin, const torch::Device& device) {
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
  const torch::Tensor anchor = embed_windows(model, set.query->descriptors, q_windows, device);
  const torch::Tensor refs = embed_windows(model, set.reference->descriptors, r_windows, device);
  return triplet_margin_loss(anchor, refs.slice(0, 0, batch_size), refs.slice(0, batch_size),
                             torch::tensor(pair_anchor).to(device), metric, margin);
}

}  // namespace seqmatchnet
