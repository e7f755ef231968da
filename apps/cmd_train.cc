// seqmatchnet train CONFIG [--set key=value]... [--out DIR [--overwrite]] [--resume DIR]

#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/experiment_setup.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/experiment/trainer_inputs.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/provenance/run_provenance.h"

namespace seqmatchnet::cli {

namespace {

struct TrainArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  std::string resume;
  bool overwrite = false;
};

int run_train(const TrainArgs& args) {
  const bool resume = !args.resume.empty();
  if (resume) {
    // Checked before the run folder is set up, so that a mistyped --resume leaves no empty run behind.
    const std::string last = (std::filesystem::path(args.resume) / "checkpoints" / "last.pt").string();
    if (!std::filesystem::is_regular_file(last)) {
      throw UserError(last + ": checkpoint not found (--resume expects the folder of an interrupted train run)");
    }
  }
  const RunFolderUse use = resume ? RunFolderUse::kResume
                                  : args.overwrite ? RunFolderUse::kOverwrite : RunFolderUse::kNewRun;
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  const std::string& out = resume ? args.resume : args.out;
  require_trainable(setup.options.model);
  check_run_folder(setup, out, "train", use);  // before the data is loaded: a refusal comes at once
  const Dataset data = load_dataset(setup.options.data);
  setup.options.data = data.options;  // config.yaml shows a release's splits and radii
  open_run_folder(setup, out, "train", use);
  const nlohmann::json provenance =
      record_run_provenance(*setup.run, {&setup.options.data, {{"config", args.config}}, setup.device.str(), ""});
  TrainerInputs inputs = trainer_inputs(setup.options, data, setup.device, setup.run->dir(), resume);
  inputs.provenance_json = training_provenance_json(provenance, resolved_config_yaml(setup.options));
  install_stop_handlers();  // SIGTERM / Ctrl-C: finish the step, save last.pt, exit
  const TrainReport report = train_model(inputs);
  if (report.interrupted) {
    spdlog::warn("stopped at {}; {}/checkpoints/last.pt holds the position: continue with `seqmatchnet train {} "
                 "--resume {}`",
                 report.interrupted_at, setup.run->dir(), args.config, setup.run->dir());
    return kInterruptedExitCode;
  }
  record_training_results(setup.run->dir(), report);
  setup.run->write_metrics(report.to_json());
  const std::string table = format_comparison_table(report, {1, 5, 20});
  if (!table.empty()) std::cout << "\n" << table << std::flush;
  spdlog::info("best epoch {}; checkpoints in {}/checkpoints, metrics in {}", report.best_epoch, setup.run->dir(),
               setup.run->file("metrics.json"));
  return 0;
}

}  // namespace

void add_train_command(CLI::App& root, Action* selected) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = root.add_subcommand("train", "Train a transform from a YAML experiment file, then evaluate it");
  cmd->add_option("config", args->config, "Experiment YAML file")->required();
  cmd->add_option("--set", args->overrides, "Override a config key: --set train.lr=0.01 (repeatable)")
      ->allow_extra_args(false);  // one key=value per --set: never swallow the CONFIG that follows
  cmd->add_option("--out", args->out, "Run folder (default runs/<name>/train)");
  CLI::Option* resume =
      cmd->add_option("--resume", args->resume, "Continue the interrupted run in this folder (its checkpoints/last.pt)");
  cmd->add_flag("--overwrite", args->overwrite,
                "Replace the run already in the run folder: remove its checkpoints/, metrics.json, config.yaml and "
                "log.txt first (without it, train refuses a folder that holds a run)")
      ->excludes(resume);
  cmd->callback([args, selected] { *selected = [args] { return run_train(*args); }; });
}

}  // namespace seqmatchnet::cli
