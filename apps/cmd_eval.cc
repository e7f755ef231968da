// seqmatchnet eval CONFIG [--checkpoint FILE] [--split train|val|test] [--set ...] [--out DIR]

#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/experiment_setup.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/experiment/eval_inputs.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/provenance/run_provenance.h"

namespace seqmatchnet::cli {

namespace {

struct EvalArgs {
  std::string config;
  std::string checkpoint;
  std::string split = "test";
  std::vector<std::string> overrides;
  std::string out;
};

int run_eval(const EvalArgs& args) {
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  check_run_folder(setup, args.out, "eval-" + args.split, RunFolderUse::kResults);
  ExperimentOptions& o = setup.options;
  const EvalInputs in = load_eval_inputs(o, setup.device, args.checkpoint, parse_choice_or_throw<SplitName>(args.split, "--split"));
  o.data = in.data.options;  // config.yaml shows a release's splits and radii
  const SeqMatchTransform& model = in.model;
  open_run_folder(setup, args.out, "eval-" + args.split, RunFolderUse::kResults);
  std::vector<InputFile> inputs = {{"config", args.config}};
  if (!args.checkpoint.empty()) inputs.push_back({"checkpoint", args.checkpoint});
  if (!in.shortlist_checkpoint.empty()) inputs.push_back({"shortlist", in.shortlist_checkpoint});
  const nlohmann::json provenance = record_run_provenance(*setup.run, {&o.data, inputs, setup.device.str(), "", nullptr});
  const RecallReport report = evaluate_inputs(in, o, setup.device);
  nlohmann::json metrics = report.to_json();
  metrics["checkpoint"] = args.checkpoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.checkpoint);
  if (!args.checkpoint.empty()) metrics["model"] = model_origin_json(args.checkpoint, in.model_provenance, provenance);
  setup.run->write_metrics(metrics);
  std::cout << fmt::format("{} ({} split, L={}, {} queries, radius {}): {}  PR-AUC {:.3f}  R@100%P {:.3f}\n",
                           in.shortlist_model ? "hierarchical"
                           : in.sequence_model ? choice_name(in.sequence_model->kind())
                           : model             ? "trained"
                                               : "raw descriptors",
                           args.split, o.eval.seq_len, report.num_queries,
                           report.radius, report.summary(), report.precision_recall->auc,
                           report.precision_recall->recall_at_100p);
  if (!args.checkpoint.empty()) {
    std::cout << fmt::format("model trained on {} ({})\n", metrics["model"]["trained_on"].get<std::string>(),
                             metrics["model"]["same_data_as_this_run"].get<bool>() ? "the data of this eval"
                                                                                    : "not the data of this eval");
  }
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& root, Action* selected) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = root.add_subcommand("eval", "Recall@N of a checkpoint (or of the raw descriptors) on a split");
  cmd->add_option("config", args->config, "Experiment YAML file")->required();
  cmd->add_option("--checkpoint", args->checkpoint, "Checkpoint (.pt from train); none = raw descriptors");
  cmd->add_option("--split", args->split, "Split to evaluate")->check(CLI::IsMember(choice_names<SplitName>()));
  cmd->add_option("--set", args->overrides, "Override a config key: --set eval.seq_len=10 (repeatable)")
      ->allow_extra_args(false);  // one key=value per --set: never swallow the CONFIG that follows
  cmd->add_option("--out", args->out, "Run folder (default runs/<name>/eval-<split>)");
  cmd->callback([args, selected] { *selected = [args] { return run_eval(*args); }; });
}

}  // namespace seqmatchnet::cli
