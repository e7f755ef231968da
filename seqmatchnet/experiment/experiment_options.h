#pragma once
// An experiment file: every section's Options, read strictly from YAML plus --set overrides.
//
// Each section's Options struct lives beside the component it configures (data/, model/,
// match/, train/, eval/); this layer only aggregates them, reads and writes them.

#include <string>
#include <vector>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/match/match_options.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/train_options.h"

namespace seqmatchnet {

struct ExperimentOptions {
  std::string name = "experiment";  // run name (default output folder runs/<name>)
  int64_t seed = 123;               // seeds the simulator-independent randomness (init, mining, order)
  std::string device = "cpu";       // cpu | cuda (| cuda:N)
  int64_t threads = 0;              // LibTorch intra-op threads; 0 = every hardware core
  DataOptions data;
  ModelOptions model;
  MatchOptions match;               // how sequence distances are aggregated (eval and mining)
  TrainOptions train;
  EvalOptions eval;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("name", name);
    v("seed", seed);
    v("device", device);
    v("threads", threads);
    v.section("data", data);
    v.section("model", model);
    v.section("match", match);
    v.section("train", train);
    v.section("eval", eval);
  }
  void check() const;
};

// Reads `path` (YAML), applies `overrides` ("key.path=value", in order), fills and checks the
// options. UserError naming the file or key on any problem.
ExperimentOptions load_experiment(const std::string& path, const std::vector<std::string>& overrides);

// Builds the options from "key.path=value" assignments applied in order to an empty config
// (suites compose cells this way). `what` names the source in messages.
ExperimentOptions experiment_from_assignments(const std::vector<std::string>& assignments, const std::string& what);

// The fully resolved config (defaults included) as YAML text, for the run folder's config.yaml.
std::string resolved_config_yaml(const ExperimentOptions& options);

// Only the keys of `options` whose values differ from the defaults, as YAML text, in the order
// resolved_config_yaml writes them: a short experiment file that loads back to exactly `options`
// (what `dataset stub` writes). `whole_entries` (dotted keys, e.g. "data.radius") are written
// whole even where they equal the defaults: what a reader of the file should see and may edit.
std::string changed_config_yaml(const ExperimentOptions& options, const std::vector<std::string>& whole_entries = {});

}  // namespace seqmatchnet
