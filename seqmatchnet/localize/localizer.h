#pragma once
// The live localiser: camera frames (or descriptors) one at a time, in arrival order, each matched
// at once against a map bundle (map_bundle.h) with the trailing window of the L frames up to it,
// the paper's test-time mode. What `seqmatchnet localize`, `map --calibrate`, `eval.mode: online`'s
// users and the ROS node run:
//
//   Localizer localizer("maps/summer", LocalizerOptions{});      // loads and verifies the map
//   for (each camera frame) {
//     const LocalizedFrame row = localizer.localize_image(image, name, seconds);
//     if (row.accepted) ... row.x, row.y (the matched place), row.confidence ...
//   }
//
// Search (LocalizerOptions::search):
//   global  every frame against the whole map: the OnlineLocalizer's ring of the last L frames'
//           distance rows (match/online_localizer.h), so the best match and its distance are
//           exactly `match --online`'s;
//   track   (the default) while localised, only the map frames within `track_window` of the
//           expected place are scored: the last accepted match advanced by the robot's estimated
//           progress (map frames per query frame, the median step of the recent accepted matches,
//           clamped into [0, 2 max(velocities)]). Each frame then costs one [L, S] product with
//           the S ~ 2 track_window + (L - 1) max(velocities) map frames its windows read, whatever
//           the map's size; the scores are the global search's arithmetic on those frames (the
//           same windows, border rule and velocities). Lost, the search is global.
//
// State and its hysteresis: `lost` until a frame's match is accepted (confidence <= the map's
// calibrated threshold for this search mode, or LocalizerOptions::threshold); then `localised`
// until `lost_after` consecutive frames go without an accepted match. So one convincing match
// localises the robot, and a few doubtful ones in a row (a tunnel, a stop) do not lose it: while
// localised, an unaccepted frame still reports its tracked match (accepted = false). A frame that
// cannot be read is a `skipped` row; it restarts the window (the frames around it are no longer
// consecutive), as does a time gap over `max_gap_seconds` and reset().
//
// Confidence: the project's uniqueness ratio (eval/precision_recall.h, match_confidence) over the
// kConfidenceRanks best scored frames: best distance / best distance of a frame farther than the
// map's radius from the best match. 0 is certain, 1 means another place matches as well. The same
// function rates `match --online`, `eval` and calibration, so their thresholds mean one thing.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/localize/map_manifest.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

struct LoadedMap;  // map_bundle.h

enum class SearchMode { kTrack, kGlobal };
constexpr std::array<Choice<SearchMode>, 2> choices(SearchMode) {
  return {{{SearchMode::kTrack, "track"}, {SearchMode::kGlobal, "global"}}};
}

enum class LocalizerState { kLost, kLocalised, kSkipped };
constexpr std::array<Choice<LocalizerState>, 3> choices(LocalizerState) {
  return {{{LocalizerState::kLost, "lost"}, {LocalizerState::kLocalised, "localised"}, {LocalizerState::kSkipped, "skipped"}}};
}

struct LocalizerOptions {
  SearchMode search = SearchMode::kTrack;  // track | global (see above)
  // Map frames on each side of the expected place scored while tracking; it must cover the
  // robot's uncertainty over `lost_after` frames and reach beyond the map's radius, or the
  // confidence finds no rival place.
  int64_t track_window = 50;
  // Consecutive frames without an accepted match after which a localised robot is lost.
  int64_t lost_after = 5;
  // A larger gap between two frames' times (seconds) restarts the window; 0 = never by time.
  double max_gap_seconds = 0;
  // Confidence at or below which a match is accepted; negative = the map's calibration for this
  // search mode (manifest.calibration); a map without one then accepts nothing (logged once).
  double threshold = -1;
  // Extra ranks reported per frame (LocalizedFrame::top_references); 0 = the best only.
  int64_t top_k = 0;
  // Near-best matches for the spread: scored frames within this share of the best distance
  // (d <= (1 + spread_margin) d_best) among the kConfidenceRanks best.
  double spread_margin = 0.05;
  // fp32 | bf16 | auto: the model's forward pass (runtime/precision.h: auto = bf16 where the CPU
  // has bf16 instructions); the map's distances are float32 whatever this says, as `match
  // --online`'s.
  Precision precision = Precision::kAuto;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("search", search);
    v("track_window", track_window);
    v("lost_after", lost_after);
    v("max_gap_seconds", max_gap_seconds);
    v("threshold", threshold);
    v("top_k", top_k);
    v("spread_margin", spread_margin);
    v("precision", precision);
  }
  // UserError("<prefix>.track_window: expected ...") for the first bad value.
  void check(const std::string& prefix) const;
};

// One row of `localize`'s output: everything known about one frame. Numbers that do not apply
// (a skipped frame's match, lat / lon of a map without a UTM zone, an unknown time) are NaN, -1
// or empty.
struct LocalizedFrame {
  static constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  int64_t frame = 0;         // arrival number, 0-based, skipped frames included
  std::string name;          // the frame's name (its file, "video.mp4#12", a topic's seq)
  double time = kNan;        // seconds, as given (a video's timestamp, a message's stamp); NaN unknown
  LocalizerState state = LocalizerState::kLost;
  SearchMode search = SearchMode::kGlobal;  // the search that scored this frame
  int64_t window = 0;        // query frames in the trailing window (1..L; 0 skipped)
  int64_t reference = -1;    // the best map frame (aligned with this frame); -1 skipped
  std::string reference_name;
  double x = kNan, y = kNan;      // its position: UTM easting / northing in metres, or the map's
                                  // own positions (y NaN for 1-D positions)
  double lat = kNan, lon = kNan;  // WGS84 degrees, when the map knows its UTM zone
  double distance = kNan;         // the best sequence distance
  double confidence = kNan;       // uniqueness ratio in [0, 1], lower = surer
  bool accepted = false;          // confidence <= the threshold in use
  double latency_ms = 0;          // this frame's own time, from its decoded image (or row) to this row
  // Where the near-best matches lie around the best one: the mean of (p - p_best)(p - p_best)^T
  // over the frames within spread_margin of the best distance (the best included), in squared
  // position units; what a pose covariance needs. 0 when only the best is near-best.
  double spread_xx = kNan, spread_xy = kNan, spread_yy = kNan;
  int64_t near_best = 0;          // how many frames that spread is over
  std::vector<int64_t> top_references;  // the top_k best map frames, best first
  std::vector<double> top_distances;    // their sequence distances
  std::string error;              // why a skipped frame was skipped (one line)
};

class Localizer {
 public:
  // Loads the map bundle at `map_dir` (load_map: every checksum verified) and its model. UserError
  // naming the file for a damaged or incomplete map; options.check("localize") first.
  Localizer(const std::string& map_dir, const LocalizerOptions& options);
  // A map already loaded (calibration runs several localisers over one map).
  Localizer(std::shared_ptr<const LoadedMap> map, const LocalizerOptions& options);
  ~Localizer();
  Localizer(Localizer&&) noexcept;
  Localizer& operator=(Localizer&&) noexcept;

  // A decoded image as data/images/image_source.h's decode_image returns it (CV_8U or CV_16U, 1
  // or 3 channels, BGR), embedded as the map's frames were (map_model.h; another size than the
  // map's is resized, said once in the log). A map built from descriptors made elsewhere cannot
  // embed images: UserError.
  LocalizedFrame localize_image(const cv::Mat& image, const std::string& name, double time = LocalizedFrame::kNan);
  // A descriptor row (`dim` values, the map's input dimension: manifest().input.dim), through the
  // map's model. UserError("<name>: a 512-D descriptor, the map takes 2048-D") otherwise.
  LocalizedFrame localize_descriptor(const float* values, int64_t dim, const std::string& name,
                                     double time = LocalizedFrame::kNan);
  // A row already in the map's space (manifest().dim values, L2-normalised: MapModel::embed of
  // the frame), for callers that embed many frames in one batch (calibration, evaluation). The
  // same row localize_image / localize_descriptor would give, but for latency_ms, which then
  // counts the search alone.
  LocalizedFrame localize_embedded(const float* values, int64_t dim, const std::string& name,
                                   double time = LocalizedFrame::kNan);
  // The row of a frame that could not be read (`why`: one line); restarts the window.
  LocalizedFrame skip(const std::string& name, double time, const std::string& why);

  // The next frame starts a new sequence (the window restarts; the state is kept).
  void reset();

  const MapManifest& manifest() const;
  const LocalizerOptions& options() const;
  // The acceptance threshold in use (negative: none, nothing is accepted).
  double threshold() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seqmatchnet
