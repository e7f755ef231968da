#pragma once
// `seqmatchnet bench --localize`: what one camera frame costs the live localiser
// (localize/localizer.h), from the decoded 64x32 image to its row, on maps of several sizes.
//
// Rows: for each model (raw patch-normalised descriptors, a 2048 -> 2048 transform, the built-in
// CNN with its default stages at 64x32, both exports with random weights: the cost does not
// depend on the weights), each map size and each search mode, the median and 95th percentile of
// localize_image over the timed frames, beside
//   forward  the frame's own embedding (MapModel: patchnorm, and the model's forward pass);
//   matvec   one float32 [S, D'] x [D'] product over the S map frames the search reads (the
//            whole map for global; tracking's window and the slopes' reach back), timed after
//            each frame so that both see the machine alike;
//   memory   the map's descriptors and the localiser's state (the OnlineLocalizer's ring and
//            border tables), as CPU tensor bytes.
// Map rows are random unit vectors; the query frames are the shared Nordland winter thumbnails
// when ../shared/data/nordland-64x32 is there, else random images. Tracking is timed localised:
// the threshold accepts every match, so every frame after the first tracks. A map that would not
// fit in the memory available now is not built: its rows say so.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

// The frame models timed.
enum class LocalizeBenchModel { kRaw, kTransform, kCnn };
constexpr std::array<Choice<LocalizeBenchModel>, 3> choices(LocalizeBenchModel) {
  return {{{LocalizeBenchModel::kRaw, "raw"}, {LocalizeBenchModel::kTransform, "transform"}, {LocalizeBenchModel::kCnn, "cnn"}}};
}

struct LocalizeBenchOptions {
  std::vector<int64_t> map_frames = {10000, 100000, 1000000};  // map sizes
  std::vector<LocalizeBenchModel> models = {LocalizeBenchModel::kRaw, LocalizeBenchModel::kTransform,
                                            LocalizeBenchModel::kCnn};
  int64_t frames = 300;           // frames timed per tracking row
  double global_seconds = 20;     // a global row's budget (frames and products): it stops after this (10 frames at least)
  int64_t seq_len = 5;            // L
  Precision precision = Precision::kAuto;  // the models' forward pass (resolved for the CPU)
  std::string nordland;           // the shared frames' folder ("" = ../shared/data/nordland-64x32)

  void check() const;
};

struct LocalizeBenchRow {
  LocalizeBenchModel model = LocalizeBenchModel::kRaw;
  int64_t map_frames = 0;
  int64_t dim = 0;           // D' of the map's rows
  std::string search;        // track | global
  int64_t frames = 0;        // frames timed (0: not run, see note)
  double median_ms = 0, p95_ms = 0;
  double forward_ms = 0;     // median of one frame's embedding
  int64_t searched = 0;      // S
  double matvec_ms = 0;      // median of one [S, D'] x [D'] product
  double memory_mib = 0;     // the map and the localiser's state
  std::string note;
};

struct LocalizeBenchReport {
  std::string cpu;           // model name and bf16 flags
  int threads = 0;
  std::string precision;     // the models' resolved precision
  std::vector<LocalizeBenchRow> rows;
  // A Markdown table (what docs/robot.md shows) with the goals' ratios under it.
  std::string format() const;
};

LocalizeBenchReport run_localize_benchmark(const LocalizeBenchOptions& options);

}  // namespace seqmatchnet
