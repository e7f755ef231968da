#pragma once
// The experiment file `seqmatchnet dataset stub` writes for two traversal folders of one route:
// the reference (the map) and the query (the drive to localise) as data.*.traversal, their
// images described by patchnorm at 64x32, the authors' radii in metres, L = 5, and train, val
// and test splits cut by distance along the route (data/route/route_splits.h) unless asked for
// none. Written through the config writer (changed_config_yaml), so it loads back to exactly the
// options built here, with a comment saying how the splits were cut.

#include <optional>
#include <string>

#include "seqmatchnet/data/route/route_splits.h"
#include "seqmatchnet/data/route/traversal_folder.h"
#include "seqmatchnet/experiment/experiment_options.h"

namespace seqmatchnet {

// The stub's L (train.seq_len, eval.seq_len): every split must hold a window of it.
inline constexpr int64_t kStubSeqLen = 5;

struct ExperimentStubOptions {
  double eval_radius = 25;      // metres: a match within this localises (the authors' posDistThr)
  double positive_radius = 10;  // metres: training positives; also the gap between splits
  std::string splits = "70,10,20";  // train, val, test percentages of the route's length, or "none"

  // UserError("--eval-radius: ...") for radii <= 0 or an eval radius below the positive one.
  void check() const;
};

struct ExperimentStub {
  ExperimentOptions options;
  std::optional<RouteSplits> splits;  // none: every frame in every split
  std::string yaml;                   // the file's text
};

// The stub for `reference` and `query` (folders as given: the file names them relative to
// where the command ran). UserError when the folders are of different UTM zones or the route
// is too short for the splits asked.
ExperimentStub experiment_stub(const TraversalFolder& reference, const TraversalFolder& query,
                               const ExperimentStubOptions& options);

}  // namespace seqmatchnet
