#include "seqmatchnet/experiment/trainer_inputs.h"

namespace seqmatchnet {

TrainerInputs trainer_inputs(const ExperimentOptions& options, const Dataset& data, const torch::Device& device,
                             const std::string& run_dir, bool resume) {
  TrainerInputs in;
  in.data = &data;
  in.model = options.model;
  in.match = options.match;
  in.train = options.train;
  in.eval = options.eval;
  in.device = device;
  in.seed = static_cast<uint64_t>(options.seed);
  in.run_dir = run_dir;
  in.resume = resume;
  return in;
}

}  // namespace seqmatchnet
