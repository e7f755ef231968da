#include "seqmatchnet/train/sequence_training.h"

#include <limits>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"

namespace seqmatchnet {

torch::Tensor descriptor_triplet_loss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                      const torch::Tensor& negatives, const torch::Tensor& pair_anchor, double margin) {
  const torch::Tensor d_ap = paired_distance(anchor, positive);                              // [B]
  const torch::Tensor d_an = paired_distance(anchor.index_select(0, pair_anchor), negatives);  // [P]
  return torch::relu(d_ap.index_select(0, pair_anchor) - d_an + margin).mean();
}

namespace {

// The descriptors of the windows starting at `starts` [K] of traversal descriptors [N, D].
torch::Tensor describe(SequenceDescriptor model, const torch::Tensor& descriptors, const torch::Tensor& starts,
                       int64_t seq_len, const torch::Device& device) {
  const torch::Tensor frames = window_frames(starts, seq_len);  // [K, L]
  const torch::Tensor windows = descriptors.index_select(0, frames.flatten()).view({frames.size(0), seq_len, -1});
  return model->forward(windows.to(device));
}

}  // namespace

torch::Tensor sequence_batch_loss(SequenceDescriptor model, const TrainingSet& set, const std::vector<Triplet>& batch,
                                  double margin, const torch::Device& device) {
  std::vector<int64_t> queries, references, pair_anchor;
  for (const Triplet& t : batch) {
    queries.push_back(t.query);
    references.push_back(t.positive);
  }
  for (size_t b = 0; b < batch.size(); ++b) {
    for (int64_t n : batch[b].negatives) {
      references.push_back(n);
      pair_anchor.push_back(static_cast<int64_t>(b));
    }
  }
  const int64_t batch_size = static_cast<int64_t>(batch.size());
  const torch::Tensor anchor = describe(model, set.query->descriptors,
                                        set.query_starts.index_select(0, torch::tensor(queries)), set.seq_len, device);
  const torch::Tensor refs = describe(model, set.reference->descriptors,
                                      set.reference_starts.index_select(0, torch::tensor(references)), set.seq_len, device);
  return descriptor_triplet_loss(anchor, refs.slice(0, 0, batch_size), refs.slice(0, batch_size),
                                 torch::tensor(pair_anchor).to(device), margin);
}

torch::Tensor sequence_mining_distances(SequenceDescriptor model, const TrainingSet& set,
                                        const std::vector<int64_t>& chunk, const torch::Device& device) {
  const torch::NoGradGuard no_grad;
  std::vector<int64_t> centres;
  centres.reserve(chunk.size());
  for (int64_t k : chunk) centres.push_back(set.queries[static_cast<size_t>(k)]);
  const torch::Tensor reference =
      embed_windows(model, set.reference->descriptors, set.reference_starts, set.seq_len, device);
  const torch::Tensor query = describe(model, set.query->descriptors,
                                       set.query_starts.index_select(0, torch::tensor(centres, torch::kInt64)),
                                       set.seq_len, device);
  torch::Tensor d = frame_distance_matrix(reference, query);
  return d.masked_fill_(~(set.reference_starts >= 0).to(d.device()).unsqueeze(1), std::numeric_limits<float>::infinity());
}

}  // namespace seqmatchnet
