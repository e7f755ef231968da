#pragma once
// The triplet loss of paper Eq. 2 with the sequence matching distance of Eq. 3.

#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/step_frames.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {

// anchor, positive: [B, L, D'] embedded windows; negatives: [P, L, D']; pair_anchor: [P] int64,
// the anchor (row of `anchor`) of each negative. metric: seqmatch (Eq. 3, mean of the L aligned
// distances) or single (centre frames only). Returns the scalar mean over the P pairs of
// max(d(a, p) - d(a, n) + margin, 0) (differentiable).
torch::Tensor triplet_margin_loss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                  const torch::Tensor& negatives, const torch::Tensor& pair_anchor,
                                  TripletMetric metric, double margin);

// The loss of a batch of mined triplets through `model`: every distinct frame the batch's
// windows touch is transformed once (windows overlap), then windows are gathered. With
// `velocities` other than [1.0] (train.velocities) and the seqmatch metric, each reference
// window is taken along every slope (match/velocity.h) and its distance to the anchor is the
// minimum over the slopes (differentiable: the gradient flows through the nearest slope).
// Image models read the windows' pixels, augmented and in micro-batches as `step` says
// (train/step_frames.h).
torch::Tensor batch_loss(FrameEncoder model, const TrainingSet& set, const std::vector<Triplet>& batch,
                         TripletMetric metric, double margin, const torch::Device& device,
                         const std::vector<double>& velocities = {1.0}, const StepFrames& step = {});

}  // namespace seqmatchnet
