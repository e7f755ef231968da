// seqmatchnet figures CONFIG [--checkpoint FILE] [--split test] [--set ...] [--out DIR] [--start Q] [--frames N]
//                            [--format png|svg]
//
// Writes the figures of a run into DIR (experiment/figure_set.h), plus metrics.json with their
// numbers and the run's report.html.

#include <iostream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "apps/experiment_setup.h"
#include "seqmatchnet/experiment/eval_inputs.h"
#include "seqmatchnet/experiment/figure_set.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/report/run_report.h"

namespace seqmatchnet::cli {

namespace {

struct FiguresArgs {
  std::string config;
  std::string checkpoint;
  SplitName split = SplitName::kTest;
  std::vector<std::string> overrides;
  std::string out;
  FigureSetOptions figures;
};

int run_figures(FiguresArgs& args) {
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  check_run_folder(setup, args.out, "figures", RunFolderUse::kResults);
  ExperimentOptions& o = setup.options;
  const EvalInputs in = load_eval_inputs(o, setup.device, args.checkpoint, args.split);
  o.data = in.data.options;  // a release's splits and radii
  // Everything is computed before the folder is opened: bad input leaves nothing behind.
  FigureSet figures = compute_figures(o, in, args.figures, setup.device);

  open_run_folder(setup, args.out, "figures", RunFolderUse::kResults);
  std::vector<InputFile> inputs = {{"config", args.config}};
  if (figures.trained) inputs.push_back({"checkpoint", args.checkpoint});
  const nlohmann::json provenance = record_run_provenance(*setup.run, {&o.data, inputs, setup.device.str(), "", nullptr});
  nlohmann::json metrics = write_figures(figures, setup.run->dir());
  metrics["checkpoint"] = args.checkpoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.checkpoint);
  if (figures.trained) metrics["model"] = model_origin_json(args.checkpoint, in.model_provenance, provenance);
  setup.run->write_metrics(metrics);
  const std::string page = report::write_run_report(setup.run->dir());

  const DistanceProfile& profile = figures.profile;
  std::cout << fmt::format("distance profile ({}, L={}, t = {}):\n  single-frame mining {:.3f}\n  sequence mining     {:.3f}\n",
                           figures.who, figures.seq_len, fmt::join(profile.offsets, " "), fmt::join(profile.single, " "),
                           fmt::join(profile.sequence, " "));
  std::cout << fmt::format("figures in {}: {}\n", setup.run->dir(), figure_files(figures));
  std::cout << "the run on one page: " << page << "\n" << std::flush;
  return 0;
}

}  // namespace

void add_figures_command(CLI::App& root, Action* selected) {
  auto args = std::make_shared<FiguresArgs>();
  CLI::App* cmd = root.add_subcommand("figures", "Figures of a run: distance profiles (paper Fig. 2), distance "
                                                  "matrices, Recall@N curves");
  cmd->add_option("config", args->config, "Experiment YAML file")->required();
  cmd->add_option("--checkpoint", args->checkpoint, "Checkpoint (.pt from train); none = raw descriptors only");
  add_choice_option(cmd, "--split", args->split, "Split to draw");
  cmd->add_option("--set", args->overrides, "Override a config key: --set eval.seq_len=10 (repeatable)")
      ->allow_extra_args(false);  // one key=value per --set: never swallow the CONFIG that follows
  cmd->add_option("--out", args->out, "Output folder (default runs/<name>/figures)");
  cmd->add_option("--start", args->figures.start, "First query frame of the distance-matrix stretch (default 0)");
  cmd->add_option("--frames", args->figures.frames, "Query frames in the distance-matrix stretch (default 300)")
      ->check(CLI::PositiveNumber);
  add_choice_option(cmd, "--format", args->figures.format, "Image format");
  cmd->add_option("--reference-images", args->figures.reference_images,
                  "The reference traversal's images, one per descriptor row (default data.reference.images): draws "
                  "matches.png");
  cmd->add_option("--query-images", args->figures.query_images, "The query traversal's images (default data.query.images)");
  cmd->add_option("--examples", args->figures.examples, "Query frames in matches.png (default 8)")->check(CLI::PositiveNumber);
  cmd->callback([args, selected] { *selected = [args] { return run_figures(*args); }; });
}

}  // namespace seqmatchnet::cli
