// seqmatchnet eval CONFIG [--checkpoint FILE] [--split train|val|test] [--set ...] [--out DIR] [--nproc N]
//
// Distributed evaluation (eval/shared_retrieval.h): with --nproc N this process launches N local
// workers (local_workers.h), as train does; a worker, or a process torchrun / a scheduler started
// with RANK and WORLD_SIZE set, retrieves its share of the query frames, and every rank gets the
// whole report. Rank 0 alone writes the run folder and prints the result.

#include <chrono>
#include <iostream>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "apps/experiment_setup.h"
#include "apps/job_options.h"
#include "apps/local_workers.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/distributed/world.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/experiment/eval_inputs.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/report/run_report.h"

namespace seqmatchnet::cli {

namespace {

struct EvalArgs {
  std::string config;
  std::string checkpoint;
  SplitName split = SplitName::kTest;
  std::vector<std::string> overrides;
  std::string out;
  JobArgs job;                     // --nproc and the workers' timeouts
};

// A worker of a distributed evaluation other than rank 0: the same inputs, its share of the
// queries, no output (rank 0 writes the run folder).
int run_eval_worker(const EvalArgs& args, const World& world, const CommunicatorOptions& comm_options) {
  spdlog::default_logger()->set_level(spdlog::level::warn);  // rank 0 says it all once
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  const EvalInputs in = load_eval_inputs(setup.options, setup.device, args.checkpoint, args.split);
  Communicator comm(world, comm_options);
  evaluate_inputs(in, setup.options, setup.device, &comm);
  return 0;
}

int run_eval(const EvalArgs& args) {
  const World world = world_from_environment();
  if (const std::optional<int> launched = run_local_workers_for_nproc(args.job.nproc, world.distributed())) {
    return *launched;
  }
  const CommunicatorOptions comm_options = args.job.communicator();
  if (!world.is_writer()) return run_eval_worker(args, world, comm_options);
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  check_run_folder(setup, args.out, "eval-" + choice_name(args.split), RunFolderUse::kResults);
  ExperimentOptions& o = setup.options;
  const EvalInputs in = load_eval_inputs(o, setup.device, args.checkpoint, args.split);
  o.data = in.data.options;  // config.yaml shows a release's splits and radii
  open_run_folder(setup, args.out, "eval-" + choice_name(args.split), RunFolderUse::kResults);
  std::vector<InputFile> inputs = {{"config", args.config}};
  if (!args.checkpoint.empty()) inputs.push_back({"checkpoint", args.checkpoint});
  if (!in.shortlist_checkpoint.empty()) inputs.push_back({"shortlist", in.shortlist_checkpoint});
  const nlohmann::json job = {{"workers", world.size}, {"workers_per_machine", world.local_size}};
  const nlohmann::json provenance = record_run_provenance(*setup.run, {&o.data, inputs, setup.device.str(), "", job});
  std::optional<Communicator> comm;
  if (world.distributed()) comm.emplace(world, comm_options);
  const RecallReport report = evaluate_inputs(in, o, setup.device, comm ? &*comm : nullptr);
  nlohmann::json metrics = report.to_json();
  metrics["checkpoint"] = args.checkpoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.checkpoint);
  if (!args.checkpoint.empty()) metrics["model"] = model_origin_json(args.checkpoint, in.model_provenance, provenance);
  setup.run->write_metrics(metrics);
  const std::string page = report::write_run_report(setup.run->dir());
  std::cout << fmt::format("{} ({} split, L={}, {} queries, radius {}): {}  PR-AUC {:.3f}  R@100%P {:.3f}\n",
                           in.shortlist_model                                   ? "hierarchical"
                           : in.model && in.model->input() == ModelInput::kWindows ? choice_name(in.model->kind())
                           : in.model                                           ? "trained"
                                                                                : "raw descriptors",
                           choice_name(args.split), o.eval.seq_len, report.num_queries,
                           report.radius, report.summary(), report.precision_recall->auc,
                           report.precision_recall->recall_at_100p);
  if (!args.checkpoint.empty()) {
    std::cout << fmt::format("model trained on {} ({})\n", metrics["model"]["trained_on"].get<std::string>(),
                             metrics["model"]["same_data_as_this_run"].get<bool>() ? "the data of this eval"
                                                                                    : "not the data of this eval");
  }
  std::cout << "the run on one page: " << page << "\n" << std::flush;
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& root, Action* selected) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = root.add_subcommand("eval", "Recall@N of a checkpoint (or of the raw descriptors) on a split");
  cmd->add_option("config", args->config, "Experiment YAML file")->required();
  cmd->add_option("--checkpoint", args->checkpoint, "Checkpoint (.pt from train); none = raw descriptors");
  add_choice_option(cmd, "--split", args->split, "Split to evaluate");
  cmd->add_option("--set", args->overrides, "Override a config key: --set eval.seq_len=10 (repeatable)")
      ->allow_extra_args(false);  // one key=value per --set: never swallow the CONFIG that follows
  cmd->add_option("--out", args->out, "Run folder (default runs/<name>/eval-<split>)");
  add_job_options(cmd, args->job,
                  "Workers to start on this machine, each retrieving a contiguous share of the query frames (with "
                  "threads = cores / N unless `threads` is set); the metrics of one process",
                  "Seconds a worker waits in a gather for a peer that does not answer (the shares themselves "
                  "are waited for without a deadline)");
  cmd->callback([args, selected] { *selected = [args] { return run_eval(*args); }; });
}

}  // namespace seqmatchnet::cli
