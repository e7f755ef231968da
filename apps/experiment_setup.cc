#include "apps/experiment_setup.h"

#include <spdlog/spdlog.h>

#include "seqmatchnet/distributed/world.h"
#include "seqmatchnet/runtime/device.h"

namespace seqmatchnet::cli {

ExperimentSetup load_experiment_setup(const std::string& config, const std::vector<std::string>& overrides) {
  ExperimentSetup setup;
  setup.options = load_experiment(config, overrides);
  setup.device = resolve_device(setup.options.device);
  configure_threads(threads_per_worker(setup.options.threads, world_from_environment()));
  spdlog::info("{}: {} threads, device {}", config, torch::get_num_threads(), setup.device.str());
  return setup;
}

std::string run_folder_path(const ExperimentSetup& setup, const std::string& out, const std::string& default_leaf) {
  return out.empty() ? "runs/" + setup.options.name + "/" + default_leaf : out;
}

void check_run_folder(const ExperimentSetup& setup, const std::string& out, const std::string& default_leaf,
                      RunFolderUse use) {
  RunFolder::check(run_folder_path(setup, out, default_leaf), use);
}

void open_run_folder(ExperimentSetup& setup, const std::string& out, const std::string& default_leaf,
                     RunFolderUse use) {
  const std::string dir = run_folder_path(setup, out, default_leaf);
  setup.run = std::make_unique<RunFolder>(dir, use);
  setup.run->write_config(resolved_config_yaml(setup.options));
  spdlog::info("output folder {}", dir);
}

}  // namespace seqmatchnet::cli
