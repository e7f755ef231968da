// seqmatchnet synth CONFIG --out DIR [--set ...]: the simulated route as ordinary files.

#include <filesystem>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/data/io/matrix_io.h"

namespace seqmatchnet::cli {

namespace {

struct SynthArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
};

int run_synth(const SynthArgs& a) {
  const ExperimentOptions options = load_experiment(a.config, a.overrides);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (!std::filesystem::is_directory(a.out)) throw UserError(a.out + ": cannot create the output folder");
  const SimulatedRoute route = simulate_route(options.data.synthetic);
  for (const auto& [name, traversal] : {std::pair{"reference", &route.reference}, {"query", &route.query}}) {
    const std::string base = (std::filesystem::path(a.out) / name).string();
    write_matrix(base + "_descriptors.npy", traversal->descriptors);
    write_matrix(base + "_positions.npy", traversal->positions);
    write_matrix(base + "_seq_bounds.npy", traversal->seq_bounds);
    spdlog::info("{}: {} frames, {}-D -> {}_{{descriptors,positions,seq_bounds}}.npy", name,
                 traversal->descriptors.rows, traversal->descriptors.cols, base);
  }
  spdlog::info("use with data.source: files, data.reference.descriptors: {}/reference_descriptors.npy, ...", a.out);
  return 0;
}

}  // namespace

void add_synth_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<SynthArgs>();
  CLI::App* cmd = root.add_subcommand("synth", "Write the simulated route of a config (data.synthetic) as .npy files");
  cmd->add_option("config", a->config, "Experiment YAML file")->required();
  cmd->add_option("--set", a->overrides, "Override a config key: --set data.synthetic.dim=4096 (repeatable)")
      ->allow_extra_args(false);  // one key=value per --set: never swallow the CONFIG that follows
  cmd->add_option("--out", a->out, "Folder for reference_*.npy and query_*.npy")->required();
  cmd->callback([a, selected] { *selected = [a] { return run_synth(*a); }; });
}

}  // namespace seqmatchnet::cli
