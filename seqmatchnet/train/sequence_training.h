#pragma once
// Training a SeqNet (model/sequence_descriptor.h) with the trainer of the transform: the same
// training set, cache refreshes, negative miner (mining.h: negative_pool sampled, the hardest
// margin-violating `negatives` kept, the per-query cache), but on sequence descriptors, as the
// authors' SeqNet release trains: one vector per window and the single-vector Euclidean
// distance, both for the triplet loss and for ranking negatives (train.loss and train.mining
// name sequence-matching metrics and do not apply).

#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {

// anchor, positive: [B, D'] descriptors; negatives: [P, D']; pair_anchor: [P] int64, the anchor
// of each negative. Returns the mean over the P pairs of max(||a - p|| - ||a - n|| + margin, 0)
// (differentiable).
torch::Tensor descriptor_triplet_loss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                      const torch::Tensor& negatives, const torch::Tensor& pair_anchor, double margin);

// The loss of a batch of mined triplets: every window of the batch (its frames' raw
// descriptors, [K, L, D]) through `model` once.
torch::Tensor sequence_batch_loss(SequenceDescriptor model, const TrainingSet& set, const std::vector<Triplet>& batch,
                                  double margin, const torch::Device& device);

// The mining distances of one cache refresh for the query entries `chunk` (indices into
// set.queries): [N_ref, chunk.size()] Euclidean distances between every reference window's
// descriptor and the chunk's query windows' under the current `model`; +inf for reference
// frames whose centred window does not fit. NegativeMiner::mine takes it as it is.
torch::Tensor sequence_mining_distances(SequenceDescriptor model, const TrainingSet& set,
                                        const std::vector<int64_t>& chunk, const torch::Device& device);

}  // namespace seqmatchnet
