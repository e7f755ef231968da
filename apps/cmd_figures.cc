// seqmatchnet figures CONFIG [--checkpoint FILE] [--split test] [--set ...] [--out DIR] [--start Q] [--frames N]
//                            [--format png|svg]
//
// Writes the figures of a run into DIR: distance_profile (the paper's Figure 2), distance_matrix
// (single-frame vs sequence distances over a stretch of the route), recall_at_n and pr_curve (raw
// L = 1, raw L = eval.seq_len, and the checkpoint at eval.seq_len), plus metrics.json with their
// numbers.

#include <iostream>
#include <memory>
#include <optional>
#include <tuple>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/experiment_setup.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/experiment/eval_inputs.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/figures/distance_profile.h"
#include "seqmatchnet/figures/matches_figure.h"
#include "seqmatchnet/figures/matrix_figure.h"
#include "seqmatchnet/figures/pr_curves.h"
#include "seqmatchnet/figures/recall_curves.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/report/run_report.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet::cli {

namespace {

struct FiguresArgs {
  std::string config;
  std::string checkpoint;
  std::string split = "test";
  std::vector<std::string> overrides;
  std::string out;
  int64_t start = 0;
  int64_t frames = 300;
  std::string format = "png";
  std::string reference_images, query_images;  // default: data.reference.images / data.query.images
  int64_t examples = 8;
};

// The frame of a traversal at split index `j`: the split's ranges (data.splits.<split>), in order.
int64_t traversal_frame(const std::vector<int64_t>& ranges, int64_t j) {
  if (ranges.empty()) return j;
  for (size_t r = 0; r + 1 < ranges.size(); r += 2) {
    const int64_t length = ranges[r + 1] - ranges[r];
    if (j < length) return ranges[r] + j;
    j -= length;
  }
  return -1;
}

// matches.png, when the images of both traversals are known: the query frames beside their
// single-frame and sequence matches and the ground truth. Everything but the drawing is done by
// plan_matches, before the run folder is opened (bad input leaves nothing behind).
struct MatchesPlan {
  std::unique_ptr<SourceFrames> reference, query;
  std::vector<MatchExample> examples;
};

std::optional<MatchesPlan> plan_matches(const FiguresArgs& args, const ExperimentOptions& o, const EvalInputs& in,
                                        const torch::Device& device) {
  const std::string reference_images = args.reference_images.empty() ? o.data.reference.images : args.reference_images;
  const std::string query_images = args.query_images.empty() ? o.data.query.images : args.query_images;
  if (reference_images.empty() || query_images.empty()) return std::nullopt;
  if (o.data.query_frame_drop > 0) {
    spdlog::warn("matches.png: not drawn with data.query_frame_drop > 0 (the split's frames are not the images' order)");
    return std::nullopt;
  }
  MatchesPlan plan;
  plan.reference = std::make_unique<SourceFrames>(open_image_source(reference_images, o.data.describe.every_nth));
  plan.query = std::make_unique<SourceFrames>(open_image_source(query_images, o.data.describe.every_nth));
  for (auto [frames, traversal, name] : {std::tuple{plan.reference.get(), &in.data.reference, &reference_images},
                                         std::tuple{plan.query.get(), &in.data.query, &query_images}}) {
    if (frames->size() != traversal->size())
      throw UserError(fmt::format("{}: {} frames, but the traversal it should show has {} (one image per descriptor row)",
                                  *name, frames->size(), traversal->size()));
  }
  MatchExamplesOptions eo;
  eo.examples = args.examples;
  eo.seq_len = o.eval.seq_len;
  eo.radius = o.data.radius.eval;
  eo.aggregation = o.match.aggregation;
  plan.examples = match_examples(in.model, in.split, eo, device);
  return plan;
}

void draw_matches(MatchesPlan& plan, const ExperimentOptions& o, const SplitData& split, const std::string& path,
                  const std::string& title) {
  const SplitOptions& ranges = o.data.splits[split.name];
  const auto frame_of = [&](bool is_reference, int64_t j) {
    return traversal_frame(is_reference ? ranges.reference : ranges.query, j);
  };
  write_matches_figure(
      path, plan.examples,
      [&](bool is_reference, int64_t j) {
        return is_reference ? plan.reference->frame(frame_of(true, j)) : plan.query->frame(frame_of(false, j));
      },
      [&](bool is_reference, int64_t j) {
        return is_reference ? plan.reference->name(frame_of(true, j)) : plan.query->name(frame_of(false, j));
      },
      o.eval.seq_len, title);
}

int run_figures(const FiguresArgs& args) {
  ExperimentSetup setup = load_experiment_setup(args.config, args.overrides);
  check_run_folder(setup, args.out, "figures", RunFolderUse::kResults);
  ExperimentOptions& o = setup.options;
  const EvalInputs in = load_eval_inputs(o, setup.device, args.checkpoint, parse_choice_or_throw<SplitName>(args.split, "--split"));
  o.data = in.data.options;  // a release's splits and radii
  if (in.sequence_model) {
    throw UserError("model.kind: the figures show sequence matching of frame descriptors; " +
                    choice_name(in.sequence_model->kind()) + " describes whole windows (use `seqmatchnet eval`)");
  }
  FrameEncoder model = in.model;
  const SplitData& split = in.split;
  const Precision precision = resolve_precision(o.eval.precision, setup.device);
  const ProductPrecisionScope precision_scope(precision);  // as eval computes the same curves
  if (args.start < 0 || args.start >= split.query.size()) {
    throw UserError(fmt::format("--start: query frame {} is outside the {} split's query frames 0..{}", args.start,
                                args.split, split.query.size() - 1));
  }
  const int64_t L = o.eval.seq_len;
  const std::string who = fmt::format("{} {}, {}", o.name, args.split, model ? "trained" : "raw descriptors");

  // Everything is computed before the folder is opened: bad input leaves nothing behind.
  DistanceProfileOptions profile_options;
  profile_options.seq_len = L;
  profile_options.negative_radius = o.data.radius.train_negative;
  const DistanceProfile profile = distance_profile(model, split, profile_options, setup.device);

  MatrixFigureOptions matrix_options;
  matrix_options.seq_len = L;
  matrix_options.start = args.start;
  matrix_options.frames = args.frames;
  matrix_options.eval_radius = o.data.radius.eval;
  const MatrixFigure matrix = matrix_figure(model, split, matrix_options, setup.device);

  EvalOptions eval = o.eval;
  eval.recall_at = recall_n_values(100);
  std::vector<RecallCurve> curves;
  std::vector<PrCurve> pr_curves;
  const auto add_curves = [&](const std::string& name, FrameEncoder m, int64_t seq_len) {
    eval.seq_len = seq_len;
    const RecallReport report = evaluate(m, split, eval, o.data.radius.eval, setup.device, o.match);
    curves.push_back(recall_curve(name, report));
    pr_curves.push_back(pr_curve(name, report));
  };
  add_curves("raw descriptors, single frame (L = 1)", nullptr, 1);
  add_curves(fmt::format("raw descriptors, sequence matching (L = {})", L), nullptr, L);
  if (model) add_curves(fmt::format("trained, sequence matching (L = {})", L), model, L);

  std::optional<MatchesPlan> matches_plan = plan_matches(args, o, in, setup.device);

  open_run_folder(setup, args.out, "figures", RunFolderUse::kResults);
  std::vector<InputFile> inputs = {{"config", args.config}};
  if (model) inputs.push_back({"checkpoint", args.checkpoint});
  const nlohmann::json provenance = record_run_provenance(*setup.run, {&o.data, inputs, setup.device.str(), "", nullptr});
  const auto file = [&](const std::string& name) { return setup.run->file(name + "." + args.format); };
  write_distance_profile(file("distance_profile"), profile, who);
  write_matrix_figure(file("distance_matrix"), matrix, who);
  write_recall_curves(file("recall_at_n"), curves, fmt::format("{} {}: Recall@N", o.name, args.split));
  write_pr_curves(file("pr_curve"), pr_curves, fmt::format("{} {}: precision-recall of the best match", o.name, args.split));
  const bool matches = matches_plan.has_value();
  if (matches)
    draw_matches(*matches_plan, o, split, setup.run->file("matches.png"),
                 fmt::format("{} {}: {} matches of evenly spaced query frames", o.name, args.split,
                             model ? "trained" : "raw descriptor"));

  nlohmann::json metrics;
  metrics["checkpoint"] = args.checkpoint.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.checkpoint);
  if (model) metrics["model"] = model_origin_json(args.checkpoint, in.model_provenance, provenance);
  metrics["split"] = args.split;
  metrics["seq_len"] = L;
  metrics["precision"] = choice_name(precision);
  metrics["distance_profile"] = {{"t", profile.offsets},
                                 {"single_frame_mining", profile.single},
                                 {"sequence_mining", profile.sequence},
                                 {"num_queries", profile.num_queries},
                                 {"num_pairs", profile.num_pairs}};
  metrics["distance_matrix"] = {{"query", {matrix.query_begin, matrix.query_end}},
                                {"reference", {matrix.reference_begin, matrix.reference_end}}};
  for (const RecallCurve& c : curves) metrics["recall_at_n"][c.name] = c.recall;
  for (const PrCurve& c : pr_curves) metrics["precision_recall"][c.name] = c.pr.to_json();
  if (matches) {
    const auto pick_json = [](const MatchPick& p) {
      return nlohmann::json{{"reference", p.reference}, {"distance", p.distance}, {"confidence", p.confidence},
                            {"correct", p.correct}};
    };
    for (const MatchExample& e : matches_plan->examples)
      metrics["matches"].push_back({{"query", e.query}, {"single_frame", pick_json(e.single)},
                                    {"sequence", pick_json(e.sequence)}, {"truth", e.truth}});
  }
  setup.run->write_metrics(metrics);
  const std::string page = report::write_run_report(setup.run->dir());

  std::cout << fmt::format("distance profile ({}, L={}, t = {}):\n  single-frame mining {:.3f}\n  sequence mining     {:.3f}\n",
                           who, L, fmt::join(profile.offsets, " "), fmt::join(profile.single, " "),
                           fmt::join(profile.sequence, " "));
  std::cout << fmt::format("figures in {}: distance_profile.{}, distance_matrix.{}, recall_at_n.{}, pr_curve.{}{}\n",
                           setup.run->dir(), args.format, args.format, args.format, args.format,
                           matches ? ", matches.png" : "");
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
  cmd->add_option("--split", args->split, "Split to draw")->check(CLI::IsMember(choice_names<SplitName>()));
  cmd->add_option("--set", args->overrides, "Override a config key: --set eval.seq_len=10 (repeatable)")
      ->allow_extra_args(false);  // one key=value per --set: never swallow the CONFIG that follows
  cmd->add_option("--out", args->out, "Output folder (default runs/<name>/figures)");
  cmd->add_option("--start", args->start, "First query frame of the distance-matrix stretch (default 0)");
  cmd->add_option("--frames", args->frames, "Query frames in the distance-matrix stretch (default 300)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--format", args->format, "Image format (default png)")->check(CLI::IsMember({"png", "svg"}));
  cmd->add_option("--reference-images", args->reference_images,
                  "The reference traversal's images, one per descriptor row (default data.reference.images): draws "
                  "matches.png");
  cmd->add_option("--query-images", args->query_images, "The query traversal's images (default data.query.images)");
  cmd->add_option("--examples", args->examples, "Query frames in matches.png (default 8)")->check(CLI::PositiveNumber);
  cmd->callback([args, selected] { *selected = [args] { return run_figures(*args); }; });
}

}  // namespace seqmatchnet::cli
