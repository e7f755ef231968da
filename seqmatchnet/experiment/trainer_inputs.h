#pragma once
// From an experiment to the trainer's inputs.

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/train/trainer.h"

namespace seqmatchnet {

// The inputs of a run of the experiment `options` on `data` (loaded from options.data; its
// resolved options are data.options), writing checkpoints into `run_dir`.
TrainerInputs trainer_inputs(const ExperimentOptions& options, const Dataset& data, const torch::Device& device,
                             const std::string& run_dir, bool resume);

}  // namespace seqmatchnet
