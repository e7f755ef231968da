#pragma once
// What train and eval share: reading the experiment and preparing the run folder and machine.

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/common/run_folder.h"
#include "seqmatchnet/config/experiment.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet::cli {

struct ExperimentSetup {
  ExperimentOptions options;
  torch::Device device = torch::kCPU;
  std::unique_ptr<RunFolder> run;
};

// Loads CONFIG with --set overrides, picks the device and sets the thread count.
ExperimentSetup load_experiment_setup(const std::string& config, const std::vector<std::string>& overrides);

// What eval-like commands work on: the model of --checkpoint (empty = raw descriptors, on the
// setup's device, in eval mode), the dataset and one split of it, windows of eval.seq_len.
// Loading the dataset may resolve setup.options.data (a release's splits and radii).
struct EvalInputs {
  SeqMatchTransform model{nullptr};
  std::string model_provenance;  // the checkpoint's training provenance (CheckpointState::provenance_json)
  Dataset data;
  SplitData split;
};
EvalInputs load_eval_inputs(ExperimentSetup& setup, const std::string& checkpoint, const std::string& split);

// Creates the run folder (`out`, or runs/<name>/<default_leaf>) and writes its config.yaml. Called
// once the inputs have been read, so that bad input leaves no run folder behind.
void open_run_folder(ExperimentSetup& setup, const std::string& out, const std::string& default_leaf);

}  // namespace seqmatchnet::cli
