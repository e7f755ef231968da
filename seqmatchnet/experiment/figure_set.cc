#include "seqmatchnet/experiment/figure_set.h"

#include <filesystem>
#include <tuple>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace {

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

// matches.png's frames and examples, when the images of both traversals are known.
std::optional<FigureSet::Matches> plan_matches(const FigureSetOptions& f, const ExperimentOptions& o,
                                               const EvalInputs& in, const FrameEncoder& model,
                                               const torch::Device& device) {
  const std::string reference_images = f.reference_images.empty() ? o.data.reference.images : f.reference_images;
  const std::string query_images = f.query_images.empty() ? o.data.query.images : f.query_images;
  if (reference_images.empty() || query_images.empty()) return std::nullopt;
  if (o.data.query_frame_drop > 0) {
    spdlog::warn("matches.png: not drawn with data.query_frame_drop > 0 (the split's frames are not the images' order)");
    return std::nullopt;
  }
  FigureSet::Matches plan;
  plan.reference = std::make_unique<SourceFrames>(open_image_source(reference_images, o.data.describe.every_nth));
  plan.query = std::make_unique<SourceFrames>(open_image_source(query_images, o.data.describe.every_nth));
  for (auto [frames, traversal, name] : {std::tuple{plan.reference.get(), &in.data.reference, &reference_images},
                                         std::tuple{plan.query.get(), &in.data.query, &query_images}}) {
    if (frames->size() != traversal->size())
      throw UserError(fmt::format("{}: {} frames, but the traversal it should show has {} (one image per descriptor row)",
                                  *name, frames->size(), traversal->size()));
  }
  const SplitOptions& ranges = o.data.splits[in.split.name];
  plan.reference_ranges = ranges.reference;
  plan.query_ranges = ranges.query;
  MatchExamplesOptions eo;
  eo.examples = f.examples;
  eo.seq_len = o.eval.seq_len;
  eo.radius = o.data.radius.eval;
  eo.aggregation = o.match.aggregation;
  plan.examples = match_examples(model, in.split, eo, device);
  return plan;
}

std::string extension(const FigureSet& figures) { return "." + choice_name(figures.format); }

}  // namespace

FigureSet compute_figures(const ExperimentOptions& o, const EvalInputs& in, const FigureSetOptions& f,
                          const torch::Device& device) {
  const FrameEncoder model = as_frame_encoder(in.model);
  if (in.model && !model) {
    throw UserError("model.kind: the figures show sequence matching of frame descriptors; " +
                    choice_name(in.model->kind()) + " describes whole windows (use `seqmatchnet eval`)");
  }
  const SplitData& split = in.split;
  const Precision precision = resolve_precision(o.eval.precision, device);
  const ProductPrecisionScope precision_scope(precision);  // as eval computes the same curves
  FigureSet figures;
  figures.name = o.name;
  figures.split = choice_name(split.name);
  if (f.start < 0 || f.start >= split.query.size()) {
    throw UserError(fmt::format("--start: query frame {} is outside the {} split's query frames 0..{}", f.start,
                                figures.split, split.query.size() - 1));
  }
  const int64_t L = o.eval.seq_len;
  figures.trained = static_cast<bool>(model);
  figures.who = fmt::format("{} {}, {}", o.name, figures.split, model ? "trained" : "raw descriptors");
  figures.seq_len = L;
  figures.precision = choice_name(precision);
  figures.format = f.format;

  DistanceProfileOptions profile_options;
  profile_options.seq_len = L;
  profile_options.negative_radius = o.data.radius.train_negative;
  figures.profile = distance_profile(model, split, profile_options, device);

  MatrixFigureOptions matrix_options;
  matrix_options.seq_len = L;
  matrix_options.start = f.start;
  matrix_options.frames = f.frames;
  matrix_options.eval_radius = o.data.radius.eval;
  figures.matrix = matrix_figure(model, split, matrix_options, device);

  EvalOptions eval = o.eval;
  eval.recall_at = recall_n_values(100);
  const auto add_curves = [&](const std::string& name, FrameEncoder m, int64_t seq_len) {
    eval.seq_len = seq_len;
    const RecallReport report = evaluate(m, split, eval, o.data.radius.eval, device, o.match);
    figures.recall_curves.push_back(recall_curve(name, report));
    figures.pr_curves.push_back(pr_curve(name, report));
  };
  add_curves("raw descriptors, single frame (L = 1)", nullptr, 1);
  add_curves(fmt::format("raw descriptors, sequence matching (L = {})", L), nullptr, L);
  if (model) add_curves(fmt::format("trained, sequence matching (L = {})", L), model, L);

  figures.matches = plan_matches(f, o, in, model, device);
  return figures;
}

nlohmann::json write_figures(FigureSet& figures, const std::string& dir) {
  const auto file = [&](const std::string& name) {
    return (std::filesystem::path(dir) / (name + extension(figures))).string();
  };
  const std::string title = figures.name + " " + figures.split;
  write_distance_profile(file("distance_profile"), figures.profile, figures.who);
  write_matrix_figure(file("distance_matrix"), figures.matrix, figures.who);
  write_recall_curves(file("recall_at_n"), figures.recall_curves, title + ": Recall@N");
  write_pr_curves(file("pr_curve"), figures.pr_curves, title + ": precision-recall of the best match");
  if (figures.matches) {
    FigureSet::Matches& m = *figures.matches;
    const auto frame_of = [&](bool is_reference, int64_t j) {
      return traversal_frame(is_reference ? m.reference_ranges : m.query_ranges, j);
    };
    write_matches_figure(
        (std::filesystem::path(dir) / "matches.png").string(), m.examples,
        [&](bool is_reference, int64_t j) {
          return is_reference ? m.reference->frame(frame_of(true, j)) : m.query->frame(frame_of(false, j));
        },
        [&](bool is_reference, int64_t j) {
          return is_reference ? m.reference->name(frame_of(true, j)) : m.query->name(frame_of(false, j));
        },
        figures.seq_len,
        fmt::format("{}: {} matches of evenly spaced query frames", title, figures.trained ? "trained" : "raw descriptor"));
  }

  nlohmann::json metrics;
  metrics["split"] = figures.split;
  metrics["seq_len"] = figures.seq_len;
  metrics["precision"] = figures.precision;
  const DistanceProfile& profile = figures.profile;
  metrics["distance_profile"] = {{"t", profile.offsets},
                                 {"single_frame_mining", profile.single},
                                 {"sequence_mining", profile.sequence},
                                 {"num_queries", profile.num_queries},
                                 {"num_pairs", profile.num_pairs}};
  const MatrixFigure& matrix = figures.matrix;
  metrics["distance_matrix"] = {{"query", {matrix.query_begin, matrix.query_end}},
                                {"reference", {matrix.reference_begin, matrix.reference_end}}};
  for (const RecallCurve& c : figures.recall_curves) metrics["recall_at_n"][c.name] = c.recall;
  for (const PrCurve& c : figures.pr_curves) metrics["precision_recall"][c.name] = c.pr.to_json();
  if (figures.matches) {
    const auto pick_json = [](const MatchPick& p) {
      return nlohmann::json{{"reference", p.reference}, {"distance", p.distance}, {"confidence", p.confidence},
                            {"correct", p.correct}};
    };
    for (const MatchExample& e : figures.matches->examples)
      metrics["matches"].push_back({{"query", e.query}, {"single_frame", pick_json(e.single)},
                                    {"sequence", pick_json(e.sequence)}, {"truth", e.truth}});
  }
  return metrics;
}

std::string figure_files(const FigureSet& figures) {
  const std::string e = extension(figures);
  return "distance_profile" + e + ", distance_matrix" + e + ", recall_at_n" + e + ", pr_curve" + e +
         (figures.matches ? ", matches.png" : "");
}

}  // namespace seqmatchnet
