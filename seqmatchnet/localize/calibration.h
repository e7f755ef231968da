#pragma once
// Calibration: the confidence threshold at which a map's accepted matches reach a target precision,
// found by localising a second drive with ground truth exactly as `localize` would (the same
// Localizer, frame by frame), once per search mode.
//
// A match is correct when its map frame lies within the map's radius of the drive's frame
// (as Recall@1); recall = correct accepted / the drive's frames that have a map frame within the
// radius. The threshold chosen is the largest at which the accepted matches' precision is at
// least the target (the most recall that precision allows):
//   global  confidences do not depend on the threshold, so one pass gives every threshold's
//           precision (the precision-recall curve of eval/precision_recall.h);
//   track   the threshold decides when the robot is localised, and so which frames are tracked:
//           each candidate threshold is a run of its own. The candidates are the global pass's
//           confidences, searched by bisection (precision falls as the threshold rises), and the
//           one kept is checked by its own run.

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/map_manifest.h"

namespace seqmatchnet {

struct LoadedMap;

// A calibration drive: its frames already through the map's model.
struct CalibrationDrive {
  torch::Tensor embedded;          // [M, D'] float32, L2-normalised rows (MapModel::embed)
  torch::Tensor positions;         // [M, P] float64, the map's position units
  torch::Tensor seq_bounds;        // [M, 2] int64: a bound restarts the window
  std::vector<std::string> names;  // [M]
  std::string source;              // the drive as given (its folder)
  std::string sha256;              // of its files, for the manifest
};

// What a drive's frames gave at one threshold.
struct OperatingPoint {
  double threshold = -1;  // negative: no threshold reaches the target
  double precision = 0, recall = 0;
  int64_t accepted = 0;
};

// The largest threshold of `confidence` [M] float64 (lower = surer) at which the accepted
// (confidence <= threshold) matches' precision, `correct` [M] bool, is >= `target`; recall over
// `with_true_match` frames.
OperatingPoint threshold_at_precision(const torch::Tensor& confidence, const torch::Tensor& correct,
                                      int64_t with_true_match, double target);

// The calibration of `map` for search mode `search` by `drive` at `target_precision` in (0, 1];
// `base` gives the localiser's other options (its threshold and search are replaced). Shows
// progress over the runs.
MapCalibration calibrate(std::shared_ptr<const LoadedMap> map, const CalibrationDrive& drive, SearchMode search,
                         double target_precision, const LocalizerOptions& base = {});

// Both search modes' calibrations, {global, track}, as calibrate() gives them, with the global
// pass over the drive (which tracking's candidate thresholds come from) run once for both.
std::pair<MapCalibration, MapCalibration> calibrate_global_and_track(std::shared_ptr<const LoadedMap> map,
                                                                     const CalibrationDrive& drive,
                                                                     double target_precision,
                                                                     const LocalizerOptions& base = {});

}  // namespace seqmatchnet
