#pragma once
// What the experiment commands (train, eval, figures) share on the command line: reading the
// experiment, preparing the machine, and opening the run folder.

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/common/run_folder.h"
#include "seqmatchnet/experiment/experiment_options.h"

namespace seqmatchnet::cli {

struct ExperimentSetup {
  ExperimentOptions options;  // as read; commands put the loaded data's resolved options back
  torch::Device device = torch::kCPU;
  std::unique_ptr<RunFolder> run;
};

// Loads CONFIG with --set overrides, picks the device and sets the thread count (`threads`, or
// when 0 the cores shared among the data-parallel workers on this machine, distributed/world.h).
ExperimentSetup load_experiment_setup(const std::string& config, const std::vector<std::string>& overrides);

// The run folder a command writes: `out`, or runs/<name>/<default_leaf>.
std::string run_folder_path(const ExperimentSetup& setup, const std::string& out, const std::string& default_leaf);

// Refuses (UserError), changing nothing, when the run folder (`out`, or runs/<name>/<default_leaf>)
// is in use by another process or holds outputs that `use` must not replace (RunFolder::check).
// Called before the long work, so that a refusal comes at once.
void check_run_folder(const ExperimentSetup& setup, const std::string& out, const std::string& default_leaf,
                      RunFolderUse use);

// Creates and locks the run folder (`out`, or runs/<name>/<default_leaf>) and writes its
// config.yaml. Called once the inputs have been read, so that bad input leaves no run folder behind.
void open_run_folder(ExperimentSetup& setup, const std::string& out, const std::string& default_leaf,
                     RunFolderUse use);

}  // namespace seqmatchnet::cli
