#pragma once
// What train and eval share: reading the experiment and preparing the run folder and machine.

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/common/run_folder.h"
#include "seqmatchnet/config/experiment.h"

namespace seqmatchnet::cli {

struct ExperimentSetup {
  ExperimentOptions options;
  torch::Device device = torch::kCPU;
  std::unique_ptr<RunFolder> run;
};

// Loads CONFIG with --set overrides, picks the device and sets the thread count.
ExperimentSetup load_experiment_setup(const std::string& config, const std::vector<std::string>& overrides);

// Creates the run folder (`out`, or runs/<name>/<default_leaf>) and writes its config.yaml. Called
// once the inputs have been read, so that bad input leaves no run folder behind.
void open_run_folder(ExperimentSetup& setup, const std::string& out, const std::string& default_leaf);

}  // namespace seqmatchnet::cli
