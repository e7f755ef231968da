#pragma once
// Training checkpoints: the model, the optimiser, and everything needed to resume exactly.
//
// A checkpoint is a LibTorch archive (torch::serialize) holding the transform's parameters
// ("model/..."), the optimiser's state ("optimizer/..."), and metadata tensors. It is written to
// a temporary name and renamed, so a kill never leaves a broken file.

#include <optional>
#include <string>

#include <torch/torch.h>

#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

struct CheckpointState {
  int64_t in_dim = 0;            // descriptor dimension D
  int64_t out_dim = 0;           // output dimension
  int64_t seq_len = 1;           // training sequence length (the export's default L)
  int64_t epoch = 0;             // epochs completed
  double best_score = -1.0;      // best validation Recall@5 so far (-1: none yet)
  int64_t best_epoch = -1;       // epoch (1-based) of best_score
  int64_t stale_epochs = 0;      // epochs since best_score improved (early stopping)
  std::string rng_state;         // the trainer's std::mt19937_64, serialised
  std::string history_json;      // per-epoch history so far (JSON array)
  std::string optimizer;         // sgd | adam: which optimiser state is stored
  torch::Tensor negative_cache;  // the miner's per-query negatives (NegativeMiner::export_cache)

  // Where a stop request interrupted epoch `epoch + 1` (trainer.cc); all empty when the
  // checkpoint was written at the end of an epoch.
  torch::Tensor epoch_order;        // [Q] int64: that epoch's shuffled order of training queries
  torch::Tensor chunk_triplets;     // the current chunk's mined triplets, flattened
  std::string epoch_position_json;  // {"chunk_start", "next_batch", "loss_sum", "steps", ...}
  bool mid_epoch() const { return !epoch_position_json.empty(); }
};

// Writes `model`, `optimizer` (may be null) and `state` to `path` atomically.
void save_checkpoint(const std::string& path, SeqMatchTransform model, torch::optim::Optimizer* optimizer,
                     const CheckpointState& state);

struct LoadedCheckpoint {
  SeqMatchTransform model{nullptr};
  CheckpointState state;
};

// Reads a checkpoint written by save_checkpoint (model on the CPU). UserError naming the file
// when it is missing or not a seqmatchnet checkpoint.
LoadedCheckpoint load_checkpoint(const std::string& path);

// The one way to load a trained model for use: the checkpoint at `path` (load_checkpoint), its
// transform moved to `device` and in eval mode. Used by eval, match, export, figures, reproduce
// and the trainer's final evaluation.
LoadedCheckpoint load_model(const std::string& path, const torch::Device& device);

// Restores the optimiser state stored in `path` into `optimizer` (built over the loaded model's
// parameters, of the kind state.optimizer names).
void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer);

}  // namespace seqmatchnet
