#pragma once
// What `seqmatchnet figures` draws of a run, as a library call: the paper's Figure 2 (distance
// profiles of single-frame and sequence mining), single-frame against sequence distance
// matrices over a stretch of the route, Recall@N and precision-recall curves (raw L = 1, raw
// L = eval.seq_len, and the model at eval.seq_len) and, where both traversals' images are known,
// matches.png. compute_figures does all the work and checks the input; write_figures only draws,
// so a command can open its run folder in between and bad input leaves nothing behind.
//
//   const FigureSet figures = compute_figures(options, inputs, figure_options, device);
//   open the run folder ...
//   const nlohmann::json metrics = write_figures(figures, run_dir);

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/experiment/eval_inputs.h"
#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/figures/distance_profile.h"
#include "seqmatchnet/figures/matches_figure.h"
#include "seqmatchnet/figures/matrix_figure.h"
#include "seqmatchnet/figures/pr_curves.h"
#include "seqmatchnet/figures/recall_curves.h"
#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {

namespace plot {
// `figures --format`'s spellings (plot/ itself knows formats by file extension).
constexpr std::array<Choice<Format>, 2> choices(Format) { return {{{Format::kPng, "png"}, {Format::kSvg, "svg"}}}; }
}  // namespace plot

// The figures' own options (`figures`' flags).
struct FigureSetOptions {
  int64_t start = 0;                  // first query frame of the distance-matrix stretch
  int64_t frames = 300;               // query frames in that stretch
  plot::Format format = plot::Format::kPng;
  std::string reference_images;       // the traversals' images for matches.png (default: data.*.images)
  std::string query_images;
  int64_t examples = 8;               // query frames in matches.png
};

// Everything the figures show, computed.
struct FigureSet {
  std::string name;        // the experiment's
  std::string split;       // the split's name
  std::string who;         // "<name> <split>, trained" or ", raw descriptors"
  bool trained = false;    // a model was given (else only the raw descriptors are drawn)
  int64_t seq_len = 5;
  std::string precision;   // of the products, as eval.precision resolved
  plot::Format format = plot::Format::kPng;
  DistanceProfile profile;
  MatrixFigure matrix;
  std::vector<RecallCurve> recall_curves;
  std::vector<PrCurve> pr_curves;
  // matches.png: the split's ranges of both traversals and the frames of their images.
  struct Matches {
    std::unique_ptr<SourceFrames> reference, query;
    std::vector<int64_t> reference_ranges, query_ranges;
    std::vector<MatchExample> examples;
  };
  std::optional<Matches> matches;
};

// The figures of `in` (its model: a per-frame one or none; its split) under `options` (eval.*,
// data.radius, match.aggregation). UserError for a window model ("model.kind: ... describes whole
// windows"), a --start outside the split, and images that do not match the traversals one to one.
FigureSet compute_figures(const ExperimentOptions& options, const EvalInputs& in, const FigureSetOptions& figure_options,
                          const torch::Device& device);

// Draws `figures` into `dir` (distance_profile, distance_matrix, recall_at_n and pr_curve in
// their format, matches.png) and returns their numbers for metrics.json ("distance_profile",
// "distance_matrix", "recall_at_n", "precision_recall", "matches", "split", "seq_len",
// "precision").
nlohmann::json write_figures(FigureSet& figures, const std::string& dir);

// The files write_figures wrote, for a message: "distance_profile.png, ..., matches.png".
std::string figure_files(const FigureSet& figures);

}  // namespace seqmatchnet
