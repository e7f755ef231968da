#pragma once
// The training loop, in phases that read top-down (train_model):
//   1. start or resume   splits, training set, model, optimiser and miner; from
//                        checkpoints/last.pt when resuming, mid-epoch if a stop interrupted it;
//   2. one epoch         per chunk of cache_refresh queries, mine at the refresh, then SGD/Adam
//                        steps on the triplet loss; a stop request (SIGTERM) ends it after the
//                        current step with the position saved in last.pt;
//   3. validate and checkpoint   the val score picks best.pt (best_epoch.h); last.pt every
//                        epoch; patience;
//   4. final report      best.pt on val and test, and the raw baselines.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/match/match_options.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/best_epoch.h"
#include "seqmatchnet/train/train_options.h"

namespace seqmatchnet {

struct TrainerInputs {
  const Dataset* data = nullptr;  // splits and radii come from data->options (resolved)
  ModelOptions model;
  MatchOptions match;             // aggregation of mining and validation distances
  TrainOptions train;
  EvalOptions eval;
  torch::Device device = torch::kCPU;
  uint64_t seed = 123;
  std::string run_dir;  // checkpoints/ is written here
  bool resume = false;  // continue from run_dir/checkpoints/last.pt
  std::string provenance_json;  // stored in every checkpoint (provenance/run_provenance.h); "" = none
  // The data-parallel job this process is a worker of (train/data_parallel.h); null = one
  // process. Every rank validates and evaluates its share of the queries
  // (eval/shared_retrieval.h); rank 0 alone writes checkpoints and its report is the one to use
  // (the others' holds the same recall, but not the history or the best epoch).
  Communicator* comm = nullptr;
};

struct TrainReport {
  nlohmann::json history = nlohmann::json::array();  // per epoch: loss, lr, triplets, val recall
  int64_t best_epoch = -1;                           // 1-based; the last epoch when there is no val
  std::optional<EpochScore> best_score;              // the best epoch's val score; none without val
  std::optional<RecallReport> val;   // best checkpoint on the val split
  std::optional<RecallReport> test;  // best checkpoint on the test split
  std::optional<RecallReport> raw_single_test;    // raw descriptors, L = 1, on the test split
  std::optional<RecallReport> raw_sequence_test;  // raw descriptors, L = eval.seq_len
  double seconds_per_epoch = 0;                   // mean over the epochs run in this process
  std::string precision = "fp32";                 // of the products, as train.precision resolved
  bool stopped_early = false;
  // A stop request (stop_request.h) ended training before its last epoch: last.pt holds where
  // it stopped, nothing was evaluated, and `--resume` continues. `interrupted_at` says where
  // ("epoch 3, step 41 of 62").
  bool interrupted = false;
  std::string interrupted_at;

  nlohmann::json to_json() const;
};

// UserError("model.kind: smoothing has no parameters to train ...") for the fixed kinds; train
// checks it before setting up a run folder, train_model again.
void require_trainable(const ModelOptions& model);

// For an image model: builds it once for the training split's pixels (UserError for no pixels,
// a backbone that does not load or gives no [B, D], a freeze prefix that names nothing, frames
// too small for the CNN), so that train refuses before it sets up a run folder. Nothing for
// the other kinds.
void require_image_model_fits(const ModelOptions& model, const Dataset& data, int64_t seq_len);

// Trains and evaluates. Throws UserError for data that cannot train (no query with a positive,
// too few frames for seq_len, ...).
TrainReport train_model(const TrainerInputs& inputs);

// Human-readable comparison of raw and trained recall (the demo's table), at those of `columns`
// that eval.recall_at computed (its first three when none is).
std::string format_comparison_table(const TrainReport& report, const std::vector<int64_t>& columns);

}  // namespace seqmatchnet
