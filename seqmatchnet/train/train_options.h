#pragma once
// The `train` section of an experiment: loss, mining, optimiser and schedule. Defaults are the
// authors' release's.

#include <array>
#include <string>
#include <vector>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

// The distance a triplet loss or the negative mining ranks by.
enum class TripletMetric {
  kSingle,    // the centre frames only (the release's "centerOnly")
  kSeqMatch,  // sequence matching, paper Eq. 3: the mean of the L order-aligned frame distances
};
constexpr std::array<Choice<TripletMetric>, 2> choices(TripletMetric) {
  return {{{TripletMetric::kSingle, "single"}, {TripletMetric::kSeqMatch, "seqmatch"}}};
}

enum class OptimizerKind { kSgd, kAdam };
constexpr std::array<Choice<OptimizerKind>, 2> choices(OptimizerKind) {
  return {{{OptimizerKind::kSgd, "sgd"}, {OptimizerKind::kAdam, "adam"}}};
}

// Random changes to training frames (image models only; train.augment). Each frame's draw is a
// fixed function of (seed, epoch, traversal, frame), so a resumed run augments exactly as an
// uninterrupted one. All zero (the default): no augmentation.
struct AugmentOptions {
  double brightness = 0;  // add U(-b, b) * 255 to every pixel of the frame
  double contrast = 0;    // scale the frame around its mean by U(1 - c, 1 + c)
  int64_t shift = 0;      // translate by up to this many pixels in x and in y (edges repeated)

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("brightness", brightness);
    v("contrast", contrast);
    v("shift", shift);
  }
  void check(const std::string& prefix) const;
  bool enabled() const { return brightness > 0 || contrast > 0 || shift > 0; }
};

struct TrainOptions {
  int64_t seq_len = 5;               // L of the training sequences
  TripletMetric loss = TripletMetric::kSeqMatch;    // single | seqmatch: the loss's distance
  TripletMetric mining = TripletMetric::kSeqMatch;  // single | seqmatch: the metric that ranks negatives
  double margin = 0.1;               // as the release: the triplet hinge uses sqrt(margin)
  int64_t epochs = 50;               // passes over the training queries
  int64_t batch_size = 16;           // queries per optimiser step
  int64_t negatives = 10;            // at most this many margin-violating negatives per query
  int64_t negative_pool = 1000;      // random potential negatives sampled per query and refresh
  int64_t hard_candidates = 100;     // violating negatives are taken among this many nearest
  int64_t cache_refresh = 1000;      // queries between rebuilds of the embedding/distance cache
  OptimizerKind optimizer = OptimizerKind::kSgd;  // sgd | adam
  double lr = 0.001;                 // learning rate at epoch 0
  double momentum = 0.9;             // SGD momentum
  double weight_decay = 0.001;       // L2 penalty (both optimisers)
  int64_t lr_step = 5;               // the rate is multiplied by lr_gamma every lr_step epochs
  double lr_gamma = 0.5;
  int64_t patience = 0;              // stop after this many epochs without a new best (train/best_epoch.h); 0 = never
  // Reference frames per query frame of the sequence distances that mine negatives and enter
  // the loss (seqmatch metric only): the minimum over these slopes, as eval.velocities
  // (match/velocity.h). [1.0] = Eq. 4, the paper's training.
  std::vector<double> velocities = {1.0};
  // fp32 | bf16 | auto (runtime/precision.h): the model's forward and backward products and every
  // distance matrix of mining, validation and the final evaluations. auto = bf16 where the CPU
  // has avx512_bf16 or amx_bf16 (or on CUDA), fp32 elsewhere: the default. Parameters, optimiser
  // state and checkpoints stay float32. In bf16 the model's products (autograd: LibTorch's) round a
  // cosine near 1 by up to ~0.004 and retrieval's (oneDNN, on AVX-512 CPUs) round only the operands,
  // so train, eval, match and a float32 export agree to bf16's error, not to 1e-5: set fp32 where
  // they must agree exactly.
  Precision precision = Precision::kAuto;
  // Image models: at most this many frames through the model in one pass. A step's distinct
  // frames beyond it are embedded in micro-batches and their gradients accumulated (exactly the
  // one-pass gradient, at the cost of a second forward pass), so a large backbone's activations
  // stay bounded; mining and validation embed in chunks of this size too.
  int64_t frames_per_pass = 1024;
  AugmentOptions augment;  // image models: brightness/contrast jitter and shifts; off by default

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("seq_len", seq_len);
    v("loss", loss);
    v("mining", mining);
    v("margin", margin);
    v("epochs", epochs);
    v("batch_size", batch_size);
    v("negatives", negatives);
    v("negative_pool", negative_pool);
    v("hard_candidates", hard_candidates);
    v("cache_refresh", cache_refresh);
    v("optimizer", optimizer);
    v("lr", lr);
    v("momentum", momentum);
    v("weight_decay", weight_decay);
    v("lr_step", lr_step);
    v("lr_gamma", lr_gamma);
    v("patience", patience);
    v("velocities", velocities);
    v("precision", precision);
    v("frames_per_pass", frames_per_pass);
    v.section("augment", augment);
  }
  void check(const std::string& prefix) const;

  // The hinge margin actually used: sqrt(margin), as the release.
  double hinge_margin() const;
};

}  // namespace seqmatchnet
