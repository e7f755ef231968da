// seqmatchnet train CONFIG [--set key=value]... [--out DIR [--overwrite]] [--resume DIR] [--nproc N]
//
// Data-parallel training (train/data_parallel.h): with --nproc N this process launches N local
// workers (local_workers.h); a worker, or a process that torchrun / a scheduler started with
// RANK and WORLD_SIZE set, joins the job (distributed/communicator.h). Rank 0 does everything a
// single process does; the other ranks read the same inputs, train their share and write nothing.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <optional>

#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/experiment_setup.h"
#include "apps/job_options.h"
#include "apps/local_workers.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stop_request.h"
#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/distributed/world.h"
#include "seqmatchnet/experiment/image_sources.h"
#include "seqmatchnet/experiment/trainer_inputs.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/model/image_encoders.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/report/run_report.h"

namespace seqmatchnet::cli {

namespace {

struct TrainArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  std::string resume;
  bool overwrite = false;
  JobArgs job;                     // --nproc and the workers' timeouts
};

// A worker of a data-parallel job other than rank 0: the same inputs, its share of the
// training, no writes (rank 0 holds the run folder's lock and writes everything).
int run_train_worker(const TrainArgs& args, const World& world, const CommunicatorOptions& comm_options) {
  spdlog::default_logger()->set_level(spdlog::level::warn);  // rank 0 says it all once
  const bool resume = !args.resume.empty();
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  const std::string dir = run_folder_path(setup, resume ? args.resume : args.out, "train");
  const Dataset data = load_experiment_dataset(setup.options.data, setup.device, pixel_channels_for(setup.options.model));
  setup.options.data = data.options;
  Communicator comm(world, comm_options);
  TrainerInputs inputs = trainer_inputs(setup.options, data, setup.device, dir, resume);
  inputs.comm = &comm;
  install_stop_handlers();
  const TrainReport report = train_model(inputs);
  return report.interrupted ? kInterruptedExitCode : 0;
}

int run_train(const TrainArgs& args) {
  const World world = world_from_environment();
  if (const std::optional<int> launched = run_local_workers_for_nproc(args.job.nproc, world.distributed())) {
    return *launched;
  }
  const CommunicatorOptions comm_options = args.job.communicator();
  if (!world.is_writer()) return run_train_worker(args, world, comm_options);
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
  const Dataset data = load_experiment_dataset(setup.options.data, setup.device, pixel_channels_for(setup.options.model));
  setup.options.data = data.options;  // config.yaml shows a release's splits and radii
  if (!resume) require_image_model_fits(setup.options.model, data, setup.options.train.seq_len);
  open_run_folder(setup, out, "train", use);
  const nlohmann::json job = {{"workers", world.size}, {"workers_per_machine", world.local_size}};
  const nlohmann::json provenance = record_run_provenance(
      *setup.run, {&setup.options.data, {{"config", args.config}}, setup.device.str(), "", job});
  std::optional<Communicator> comm;
  if (world.distributed()) comm.emplace(world, comm_options);
  TrainerInputs inputs = trainer_inputs(setup.options, data, setup.device, setup.run->dir(), resume);
  if (comm) inputs.comm = &*comm;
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
  const std::string page = report::write_run_report(setup.run->dir());
  const std::string table = format_comparison_table(report, {1, 5, 20});
  if (!table.empty()) std::cout << "\n" << table << std::flush;
  spdlog::info("best epoch {}; checkpoints in {}/checkpoints, metrics in {}, the run on one page: {}", report.best_epoch,
               setup.run->dir(), setup.run->file("metrics.json"), page);
  return 0;
}

}  // namespace

void add_train_command(CLI::App& root, Action* selected) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = root.add_subcommand("train",
                                       "Train a model (the transform, the built-in CNN or a TorchScript backbone) from "
                                       "a YAML experiment file, then evaluate it");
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
  add_job_options(cmd, args->job,
                  "Data-parallel workers to start on this machine (each with threads = cores / N unless `threads` "
                  "is set); the same results as one process",
                  "Seconds a worker waits in an all-reduce for a peer that does not answer");
  cmd->callback([args, selected] { *selected = [args] { return run_train(*args); }; });
}

}  // namespace seqmatchnet::cli
