#include "apps/experiment_setup.h"

#include <spdlog/spdlog.h>

#include "seqmatchnet/train/checkpoint.h"

namespace seqmatchnet::cli {

ExperimentSetup load_experiment_setup(const std::string& config, const std::vector<std::string>& overrides) {
  ExperimentSetup setup;
  setup.options = load_experiment(config, overrides);
  setup.device = resolve_device(setup.options.device);
  configure_threads(setup.options.threads);
  spdlog::info("{}: {} threads, device {}", config, torch::get_num_threads(), setup.device.str());
  return setup;
}

EvalInputs load_eval_inputs(ExperimentSetup& setup, const std::string& checkpoint, const std::string& split) {
  ExperimentOptions& o = setup.options;
  EvalInputs in;
  if (!checkpoint.empty()) {
    LoadedCheckpoint loaded = load_checkpoint(checkpoint);
    in.model = loaded.model;
    in.model_provenance = loaded.state.provenance_json;
    in.model->to(setup.device);
    in.model->eval();
  }
  in.data = load_dataset(o.data);
  if (in.model) require_input_dim(checkpoint, in.model->in_dim(), "the data", in.data.reference.dim());
  in.split = *select_split(in.data, o.data, split, /*whole_if_unset=*/true, o.eval.seq_len);
  return in;
}

void open_run_folder(ExperimentSetup& setup, const std::string& out, const std::string& default_leaf) {
  const std::string dir = out.empty() ? "runs/" + setup.options.name + "/" + default_leaf : out;
  setup.run = std::make_unique<RunFolder>(dir);
  setup.run->write_config(resolved_config_yaml(setup.options));
  spdlog::info("output folder {}", dir);
}

}  // namespace seqmatchnet::cli
