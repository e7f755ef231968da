#include "apps/experiment_setup.h"

#include <spdlog/spdlog.h>

namespace seqmatchnet::cli {

ExperimentSetup setup_experiment(const std::string& config, const std::vector<std::string>& overrides,
                                 const std::string& out, const std::string& default_leaf) {
  ExperimentSetup setup;
  setup.options = load_experiment(config, overrides);
  setup.device = resolve_device(setup.options.device);
  configure_threads(setup.options.threads);
  const std::string dir = out.empty() ? "runs/" + setup.options.name + "/" + default_leaf : out;
  setup.run = std::make_unique<RunFolder>(dir);
  setup.run->write_config(resolved_config_yaml(setup.options));
  spdlog::info("{}: {} threads, device {}, output {}", config, torch::get_num_threads(), setup.device.str(), dir);
  return setup;
}

}  // namespace seqmatchnet::cli
