#include "seqmatchnet/localize/calibration.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/eval/precision_recall.h"
#include "seqmatchnet/eval/recall.h"
#include "seqmatchnet/localize/map_bundle.h"

namespace seqmatchnet {

OperatingPoint threshold_at_precision(const torch::Tensor& confidence, const torch::Tensor& correct,
                                      int64_t with_true_match, double target) {
  const torch::Tensor c = confidence.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor ok = correct.to(torch::kCPU, torch::kBool).contiguous();
  const int64_t m = c.size(0);
  const double* conf = c.data_ptr<double>();
  const bool* hit = ok.data_ptr<bool>();
  std::vector<int64_t> order(static_cast<size_t>(m));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return conf[a] < conf[b]; });
  OperatingPoint best;
  int64_t accepted = 0, right = 0;
  for (size_t i = 0; i < order.size();) {
    const double t = conf[order[i]];
    if (!std::isfinite(t)) break;  // never accepted
    for (; i < order.size() && conf[order[i]] == t; ++i, ++accepted) right += hit[order[i]] ? 1 : 0;
    const double precision = static_cast<double>(right) / static_cast<double>(accepted);
    if (precision >= target) {
      best.threshold = t;
      best.precision = precision;
      best.recall = with_true_match > 0 ? static_cast<double>(right) / static_cast<double>(with_true_match) : 0.0;
      best.accepted = accepted;
    }
  }
  return best;
}

namespace {

// One pass of the localiser over the drive.
struct DriveRun {
  torch::Tensor confidence;  // [M] float64
  torch::Tensor correct;     // [M] bool: the best match lies within the radius
  torch::Tensor accepted;    // [M] bool
};

DriveRun run_drive(const std::shared_ptr<const LoadedMap>& map, const CalibrationDrive& drive, const LocalizerOptions& o) {
  Localizer localizer(map, o);
  const torch::Tensor embedded = drive.embedded.to(torch::kCPU, torch::kFloat32).contiguous();
  const torch::Tensor bounds = drive.seq_bounds.to(torch::kCPU, torch::kLong).contiguous();
  const torch::Tensor query = drive.positions.to(torch::kCPU, torch::kFloat64).contiguous();
  const torch::Tensor reference = map->positions.to(torch::kCPU, torch::kFloat64).contiguous();
  const int64_t m = embedded.size(0), d = embedded.size(1), p = query.size(1);
  DriveRun run{torch::empty({m}, torch::kFloat64), torch::empty({m}, torch::kBool), torch::empty({m}, torch::kBool)};
  const float* rows = embedded.data_ptr<float>();
  const int64_t* b = bounds.data_ptr<int64_t>();
  const double* q = query.data_ptr<double>();
  const double* r = reference.data_ptr<double>();
  for (int64_t j = 0; j < m; ++j) {
    if (j > 0 && b[2 * j] == j) localizer.reset();  // a new sequence of the drive
    const LocalizedFrame row = localizer.localize_embedded(rows + j * d, d, drive.names[static_cast<size_t>(j)]);
    double sq = 0;
    for (int64_t a = 0; a < p; ++a) sq += (r[row.reference * p + a] - q[j * p + a]) * (r[row.reference * p + a] - q[j * p + a]);
    run.confidence[j] = row.confidence;
    run.correct[j] = std::sqrt(sq) <= map->manifest.radius;
    run.accepted[j] = row.accepted;
  }
  return run;
}

OperatingPoint point_of(const DriveRun& run, double threshold, int64_t with_true_match) {
  OperatingPoint point;
  point.threshold = threshold;
  point.accepted = run.accepted.sum().item<int64_t>();
  const int64_t right = (run.accepted & run.correct).sum().item<int64_t>();
  point.precision = point.accepted > 0 ? static_cast<double>(right) / static_cast<double>(point.accepted) : 0.0;
  point.recall = with_true_match > 0 ? static_cast<double>(right) / static_cast<double>(with_true_match) : 0.0;
  return point;
}

// What every search mode's calibration starts from: the drive's frames with a true match in the
// map, and the global pass over the drive (its confidences are tracking's candidate thresholds).
struct GlobalPass {
  int64_t with_true_match = 0;
  DriveRun run;
};

GlobalPass global_pass(const std::shared_ptr<const LoadedMap>& map, const CalibrationDrive& drive,
                       double target_precision, const LocalizerOptions& base) {
  if (!(target_precision > 0 && target_precision <= 1)) {
    throw UserError("--target-precision: expected a precision in (0, 1], got " + std::to_string(target_precision));
  }
  const int64_t m = drive.embedded.size(0);
  if (m < 1) throw UserError(drive.source + ": the calibration drive has no frames");
  if (drive.positions.size(1) != map->positions.size(1)) {
    throw UserError(drive.source + ": positions of " + std::to_string(drive.positions.size(1)) + " columns, the map's have " +
                    std::to_string(map->positions.size(1)));
  }
  GlobalPass pass;
  pass.with_true_match =
      (nearest_reference_distance(map->positions, drive.positions) <= map->manifest.radius).sum().item<int64_t>();
  LocalizerOptions o = base;
  o.search = SearchMode::kGlobal;
  o.threshold = 0;  // global matches and confidences do not depend on it
  pass.run = run_drive(map, drive, o);
  return pass;
}

MapCalibration calibrate_from(const GlobalPass& pass, const std::shared_ptr<const LoadedMap>& map,
                              const CalibrationDrive& drive, SearchMode search, double target_precision,
                              const LocalizerOptions& base) {
  const int64_t m = drive.embedded.size(0);
  const int64_t with_true_match = pass.with_true_match;
  const DriveRun& global = pass.run;
  LocalizerOptions o = base;
  OperatingPoint point = threshold_at_precision(global.confidence, global.correct, with_true_match, target_precision);
  DriveRun chosen = global;
  if (search == SearchMode::kTrack) {
    // Candidates: the global pass's distinct confidences, ascending; bisection for the largest whose
    // own tracking run reaches the target (index -1: accept nothing).
    std::vector<double> candidates;
    const torch::Tensor sorted = std::get<0>(torch::sort(global.confidence));
    for (int64_t i = 0; i < m; ++i) {
      const double c = sorted[i].item<double>();
      if (std::isfinite(c) && (candidates.empty() || c != candidates.back())) candidates.push_back(c);
    }
    o.search = SearchMode::kTrack;
    std::map<int64_t, std::pair<DriveRun, OperatingPoint>> runs;
    Progress progress("calibrating tracking", static_cast<int64_t>(std::ceil(std::log2(candidates.size() + 2))) + 1, "runs");
    const auto reaches = [&](int64_t index) {
      o.threshold = candidates[static_cast<size_t>(index)];
      DriveRun run = run_drive(map, drive, o);
      const OperatingPoint at = point_of(run, o.threshold, with_true_match);
      runs.emplace(index, std::make_pair(std::move(run), at));
      progress.advance(1);
      return at.accepted > 0 && at.precision >= target_precision;
    };
    int64_t lo = -1, hi = static_cast<int64_t>(candidates.size());
    if (hi > 0 && reaches(hi - 1)) lo = hi - 1;
    else --hi;
    while (hi - lo > 1) {
      const int64_t mid = lo + (hi - lo) / 2;
      (reaches(mid) ? lo : hi) = mid;
    }
    progress.finish();
    if (lo >= 0) {
      chosen = runs.at(lo).first;
      point = runs.at(lo).second;
    } else {
      point = OperatingPoint{};
    }
  }
  MapCalibration c;
  c.calibrated = true;
  c.target_precision = target_precision;
  c.threshold = point.threshold;
  c.precision = point.precision;
  c.recall = point.recall;
  c.frames = m;
  c.with_true_match = with_true_match;
  c.accepted = point.accepted;
  c.query = drive.source;
  c.query_sha256 = drive.sha256;
  const PrecisionRecall curve = precision_recall(chosen.confidence, chosen.correct, with_true_match);
  c.curve_precision = curve.precision;
  c.curve_recall = curve.recall;
  c.curve_threshold = curve.threshold;
  if (point.threshold < 0) {
    spdlog::warn("{}: no threshold gives --search {} precision {:.3f} on this drive: the map accepts nothing there",
                 drive.source, choice_name(search), target_precision);
  } else {
    spdlog::info("calibrated --search {}: threshold {:.4f} accepts {} of {} frames, precision {:.3f}, recall {:.3f}",
                 choice_name(search), point.threshold, point.accepted, m, point.precision, point.recall);
  }
  return c;
}

}  // namespace

MapCalibration calibrate(std::shared_ptr<const LoadedMap> map, const CalibrationDrive& drive, SearchMode search,
                         double target_precision, const LocalizerOptions& base) {
  return calibrate_from(global_pass(map, drive, target_precision, base), map, drive, search, target_precision, base);
}

std::pair<MapCalibration, MapCalibration> calibrate_global_and_track(std::shared_ptr<const LoadedMap> map,
                                                                     const CalibrationDrive& drive,
                                                                     double target_precision,
                                                                     const LocalizerOptions& base) {
  const GlobalPass pass = global_pass(map, drive, target_precision, base);
  MapCalibration global = calibrate_from(pass, map, drive, SearchMode::kGlobal, target_precision, base);
  return {std::move(global), calibrate_from(pass, map, drive, SearchMode::kTrack, target_precision, base)};
}

}  // namespace seqmatchnet
