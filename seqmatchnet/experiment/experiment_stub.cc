#include "seqmatchnet/experiment/experiment_stub.h"

#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/release/db_writer.h"

namespace seqmatchnet {

namespace {

std::string folder_name(const std::string& dir) { return std::filesystem::path(dir).lexically_normal().string(); }

// How the splits were cut, as the comment above the file's keys.
std::string splits_comment(const std::optional<RouteSplits>& s, const std::string& reference_dir) {
  if (!s) {
    return "# No splits (dataset stub --splits none): train, validation and test all use every frame, and\n"
           "# best.pt is the last epoch. Set data.splits to hold frames out.\n";
  }
  std::string out = fmt::format(
      "# data.splits are cut by distance along {} ({:.0f} m; dataset stub --splits): frame ranges\n"
      "# [begin, end) of each traversal, a gap of {:g} m (the positive radius) before val and before\n"
      "# test; a query frame is in the split of its nearest reference frame, and in none where another\n"
      "# split's frames are within that gap of it. Change them as you like:\n",
      reference_dir, s->route_metres, s->gap_metres);
  const std::pair<const char*, const RouteSplit*> parts[] = {{"train", &s->train}, {"val", &s->val}, {"test", &s->test}};
  for (const auto& [name, split] : parts) {
    if (split->reference.empty()) continue;
    out += fmt::format("#   {:<5}  {:.0f}-{:.0f} m, {} reference and {} query frames\n", name, split->from_metres,
                       split->to_metres, split->reference_frames, split->query_frames);
  }
  return out;
}

}  // namespace

void ExperimentStubOptions::check() const {
  require(positive_radius > 0, "", "--positive-radius", "metres > 0, got " + std::to_string(positive_radius));
  require(eval_radius >= positive_radius, "", "--eval-radius",
          "metres >= --positive-radius (" + std::to_string(positive_radius) + "), got " + std::to_string(eval_radius));
}

ExperimentStub experiment_stub(const TraversalFolder& reference, const TraversalFolder& query,
                               const ExperimentStubOptions& o) {
  o.check();
  // The .db's checks (one UTM zone, ...), and the positions it read for them.
  const DbStruct db = make_db_struct(reference, query, "train", "stub", o.eval_radius, o.positive_radius);
  const std::string reference_dir = folder_name(reference.dir), query_dir = folder_name(query.dir);
  ExperimentStub stub;
  if (o.splits != "none") {
    stub.splits = split_by_distance(db.utm_db, db.utm_q,
                                    parse_split_shares(o.splits, "--splits"), o.positive_radius, kStubSeqLen,
                                    reference_dir + "/", query_dir + "/");
  }
  ExperimentOptions& e = stub.options;
  e.name = reference.name + "-" + query.name;
  e.data.source = DataSource::kFiles;
  e.data.reference.traversal = reference_dir;
  e.data.query.traversal = query_dir;
  e.data.describe.method = DescribeMethod::kPatchNorm;
  e.data.describe.size = {64, 32};
  e.data.radius = {o.eval_radius, o.positive_radius, o.eval_radius};
  if (stub.splits) {
    e.data.splits.train = {stub.splits->train.reference, stub.splits->train.query};
    e.data.splits.val = {stub.splits->val.reference, stub.splits->val.query};
    e.data.splits.test = {stub.splits->test.reference, stub.splits->test.query};
  }
  e.train.seq_len = kStubSeqLen;
  e.train.epochs = 5;
  e.train.optimizer = OptimizerKind::kAdam;
  e.train.lr = 0.0001;
  e.train.weight_decay = 0;
  e.eval.seq_len = kStubSeqLen;
  e.check();
  stub.yaml = fmt::format(
                  "# Written by `seqmatchnet dataset stub`: {} (reference) against {} (query).\n"
                  "# Paths are as given to the command (relative to where it ran). Radii in metres, as the\n"
                  "# authors' (10 m training positives, 25 m localisation), all three written out. Every other\n"
                  "# key not here has its default (docs/experiments.md); `seqmatchnet train` writes them all\n"
                  "# into its run's config.yaml.\n",
                  reference_dir, query_dir) +
              splits_comment(stub.splits, reference_dir) + changed_config_yaml(e, {"data.radius"});
  return stub;
}

}  // namespace seqmatchnet
