#pragma once
// The training loop: mining at every cache refresh, SGD/Adam steps on the triplet loss,
// validation every epoch, best/last checkpoints, early stopping and resuming.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "seqmatchnet/config/experiment.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/train_options.h"

namespace seqmatchnet {

struct TrainerInputs {
  const Dataset* data = nullptr;
  DataOptions data_options;
  TransformOptions model;
  TrainOptions train;
  EvalOptions eval;
  torch::Device device = torch::kCPU;
  uint64_t seed = 123;
  std::string run_dir;  // checkpoints/ is written here
  bool resume = false;  // continue from run_dir/checkpoints/last.pt
  std::string provenance_json;  // stored in every checkpoint (provenance/run_provenance.h); "" = none
};

// The inputs of a run of the experiment `options` on `data` (already loaded with
// options.data, which the loader may have resolved), writing checkpoints into `run_dir`.
TrainerInputs trainer_inputs(const ExperimentOptions& options, const Dataset& data, const torch::Device& device,
                             const std::string& run_dir, bool resume);

struct TrainReport {
  nlohmann::json history = nlohmann::json::array();  // per epoch: loss, lr, triplets, val recall
  int64_t best_epoch = -1;                           // 1-based; the last epoch when there is no val
  double best_val_recall5 = -1;
  std::optional<RecallReport> val;   // best checkpoint on the val split
  std::optional<RecallReport> test;  // best checkpoint on the test split
  std::optional<RecallReport> raw_single_test;    // raw descriptors, L = 1, on the test split
  std::optional<RecallReport> raw_sequence_test;  // raw descriptors, L = eval.seq_len
  double seconds_per_epoch = 0;                   // mean over the epochs run in this process
  bool stopped_early = false;

  nlohmann::json to_json() const;
};

// Trains and evaluates. Throws UserError for data that cannot train (no query with a positive,
// too few frames for seq_len, ...).
TrainReport train_model(const TrainerInputs& inputs);

// Human-readable comparison of raw and trained recall (the demo's table).
std::string format_comparison_table(const TrainReport& report, const std::vector<int64_t>& columns);

}  // namespace seqmatchnet
