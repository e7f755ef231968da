#include "seqmatchnet/localize/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/eval/precision_recall.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "seqmatchnet/localize/map_model.h"
#include "seqmatchnet/localize/track_scorer.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

void LocalizerOptions::check(const std::string& prefix) const {
  require(track_window >= 1, prefix, "track_window", "at least 1 map frame, got " + std::to_string(track_window));
  require(lost_after >= 1, prefix, "lost_after", "at least 1 frame, got " + std::to_string(lost_after));
  require(max_gap_seconds >= 0 && std::isfinite(max_gap_seconds), prefix, "max_gap_seconds",
          "seconds >= 0 (0 = never), got " + fmt::format("{:g}", max_gap_seconds));
  require(std::isfinite(threshold), prefix, "threshold", "a confidence in [0, 1] (negative = the map's calibration)");
  require(top_k >= 0, prefix, "top_k", "K >= 0, got " + std::to_string(top_k));
  require(spread_margin >= 0 && std::isfinite(spread_margin), prefix, "spread_margin",
          "a share >= 0 of the best distance, got " + fmt::format("{:g}", spread_margin));
}

namespace {

// The acceptance threshold `options` asks for on `map`; negative when there is none.
double threshold_for(const MapManifest& m, const LocalizerOptions& o, const std::string& dir) {
  if (o.threshold >= 0) return o.threshold;
  const MapCalibration& c = m.calibration(o.search == SearchMode::kTrack);
  if (!c.calibrated) {
    spdlog::warn("{}: the map is not calibrated for --search {}: no match is accepted (build it with --calibrate, or "
                 "give --threshold)",
                 dir, choice_name(o.search));
    return -1;
  }
  if (c.threshold < 0) {
    spdlog::warn("{}: its calibration reached no threshold at precision {:.3f}: no match is accepted", dir,
                 c.target_precision);
  }
  return c.threshold;
}

// The model's precision for `requested`, said once when it is not the one the map's frames were
// embedded in (their rows then differ by the rounding of bf16).
Precision model_precision(const MapManifest& m, Precision requested, const std::string& dir) {
  const Precision p = resolve_precision(requested, torch::kCPU);
  if (m.model != MapModelKind::kNone && p != m.embedding_precision) {
    spdlog::info("{}: the map's frames were embedded in {}, this run's in {} (--precision)", dir,
                 choice_name(m.embedding_precision), choice_name(p));
  }
  return p;
}

}  // namespace

struct Localizer::Impl {
  // An accepted match: which map frame, at which arrival.
  struct Fix {
    int64_t frame = 0, reference = 0;
  };

  std::shared_ptr<const LoadedMap> map;
  LocalizerOptions options;
  MapModel model;
  double threshold = -1;
  int64_t seq_len = 1;
  OnlineLocalizer global;
  TrackScorer tracker;
  torch::Tensor positions;  // [N, P] float64, contiguous
  torch::Tensor latlon;     // [N, 2] float64, contiguous; undefined without a UTM zone

  // The trailing window: the last L embedded frames (ring), how many since the last restart.
  torch::Tensor recent;
  int64_t seen = 0;
  bool global_current = false;  // the OnlineLocalizer's ring holds the window's frames

  int64_t frames = 0;           // arrival number of the next frame
  double last_time = LocalizedFrame::kNan;
  LocalizerState state = LocalizerState::kLost;
  int64_t misses = 0;           // consecutive frames without an accepted match
  std::vector<Fix> fixes;       // accepted matches since the robot was last localised (at most 2L)
  bool told_resize = false;

  Impl(std::shared_ptr<const LoadedMap> m, const LocalizerOptions& o)
      : map(std::move(m)),
        options(o),
        model(map->manifest, map->model_path, model_precision(map->manifest, o.precision, map->dir)),
        threshold(threshold_for(map->manifest, o, map->dir)),
        seq_len(map->manifest.seq_len),
        global(map->descriptors, map->seq_bounds, map->manifest.seq_len, map->manifest.velocities),
        tracker(map->descriptors, map->seq_bounds, map->manifest.seq_len, map->manifest.velocities),
        positions(map->positions.to(torch::kCPU, torch::kFloat64).contiguous()),
        latlon(map->latlon.defined() ? map->latlon.to(torch::kCPU, torch::kFloat64).contiguous() : torch::Tensor()),
        recent(torch::zeros({map->manifest.seq_len, map->manifest.dim}, torch::kFloat32)) {}

  void restart_window() {
    seen = 0;
    global.reset();
    global_current = true;  // an empty ring holds every frame of an empty window
  }

  // The window's frames, newest first: [w, D'].
  torch::Tensor window_rows(int64_t w) const {
    std::vector<int64_t> order;
    for (int64_t l = 0; l < w; ++l) order.push_back(((seen - 1 - l) % seq_len + seq_len) % seq_len);
    return recent.index_select(0, torch::tensor(order, torch::kLong));
  }

  // Map frames per query frame: the median step of the recent accepted matches, clamped; 1 (the
  // diagonal) until two are known.
  double progress() const {
    const double fastest = 2 * *std::max_element(map->manifest.velocities.begin(), map->manifest.velocities.end());
    std::vector<double> steps;
    for (size_t i = 1; i < fixes.size(); ++i) {
      steps.push_back(static_cast<double>(fixes[i].reference - fixes[i - 1].reference) /
                      static_cast<double>(fixes[i].frame - fixes[i - 1].frame));
    }
    if (steps.empty()) return 1.0;
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    return std::clamp(steps[steps.size() / 2], 0.0, fastest);
  }

  // The K best of the whole map for the window ending at the newest frame.
  OnlineMatch search_global(int64_t k) {
    if (!global_current) {
      // Tracked frames never reached the ring: give it the window's older frames again (their
      // distance rows are the same whenever they are computed).
      global.reset();
      const torch::Tensor rows = window_rows(std::min(seen, seq_len));
      for (int64_t l = rows.size(0) - 1; l >= 1; --l) global.localize(rows[l], 1);
      global_current = true;
    }
    return global.localize(recent[(seen - 1) % seq_len], k);
  }

  // The K best of the map frames near the expected place.
  OnlineMatch search_track(int64_t k) {
    const int64_t n = map->manifest.frames;
    const Fix& last = fixes.back();
    const int64_t expected = last.reference + std::llround(progress() * static_cast<double>(frames - last.frame));
    const int64_t centre = std::clamp<int64_t>(expected, 0, n - 1);
    const int64_t lo = std::max<int64_t>(0, centre - options.track_window);
    const int64_t hi = std::min<int64_t>(n, centre + options.track_window + 1);
    const int64_t w = std::min(seen, seq_len);
    const torch::Tensor scores = tracker.scores(window_rows(w), lo, hi);
    const auto [distances, indices] = torch::topk(scores, std::min(k, hi - lo), 0, /*largest=*/false, /*sorted=*/true);
    global_current = false;
    return {indices + lo, distances, w};
  }

  LocalizedFrame localize(const torch::Tensor& embedded, const std::string& name, double time,
                          std::chrono::steady_clock::time_point start) {
    LocalizedFrame row;
    row.frame = frames;
    row.name = name;
    row.time = time;
    if (options.max_gap_seconds > 0 && std::isfinite(time) && std::isfinite(last_time) &&
        time - last_time > options.max_gap_seconds) {
      restart_window();
    }
    if (std::isfinite(time)) last_time = time;
    recent[seen % seq_len].copy_(embedded);
    ++seen;
    const int64_t k = std::max(options.top_k, kConfidenceRanks);
    const bool track = options.search == SearchMode::kTrack && state == LocalizerState::kLocalised && !fixes.empty();
    const OnlineMatch match = track ? search_track(k) : search_global(k);
    row.search = track ? SearchMode::kTrack : SearchMode::kGlobal;
    row.window = match.window;
    const torch::Tensor indices = match.indices.to(torch::kLong).contiguous();
    const torch::Tensor distances = match.distances.to(torch::kFloat32).contiguous();
    row.confidence = match_confidence(indices.unsqueeze(0), distances.unsqueeze(0), positions, map->manifest.radius)[0]
                         .item<double>();
    row.accepted = threshold >= 0 && row.confidence <= threshold;
    fill_match(row, indices, distances);
    update_state(row);
    ++frames;
    row.latency_ms = 1000.0 * seconds_since(start);
    return row;
  }

  void fill_match(LocalizedFrame& row, const torch::Tensor& indices, const torch::Tensor& distances) const {
    const int64_t* ix = indices.data_ptr<int64_t>();
    const float* d = distances.data_ptr<float>();
    const int64_t ranks = indices.size(0);
    const int64_t best = ix[0];
    row.reference = best;
    row.reference_name = map->names[static_cast<size_t>(best)];
    row.distance = d[0];
    const double* p = positions.data_ptr<double>();
    const int64_t dims = positions.size(1);
    row.x = p[best * dims];
    row.y = dims > 1 ? p[best * dims + 1] : LocalizedFrame::kNan;
    if (latlon.defined()) {
      const double* ll = latlon.data_ptr<double>();
      row.lat = ll[best * 2];
      row.lon = ll[best * 2 + 1];
    }
    // Near-best: within spread_margin of the best distance, among the ranks scored.
    double xx = 0, xy = 0, yy = 0;
    int64_t near = 0;
    for (int64_t r = 0; r < ranks && std::isfinite(d[r]) && d[r] <= (1 + options.spread_margin) * d[0]; ++r) {
      const double dx = p[ix[r] * dims] - row.x, dy = dims > 1 ? p[ix[r] * dims + 1] - row.y : 0.0;
      xx += dx * dx;
      xy += dx * dy;
      yy += dy * dy;
      ++near;
    }
    row.near_best = near;
    if (near > 0) {
      row.spread_xx = xx / static_cast<double>(near);
      row.spread_xy = xy / static_cast<double>(near);
      row.spread_yy = yy / static_cast<double>(near);
    }
    for (int64_t r = 0; r < std::min(options.top_k, ranks); ++r) {
      row.top_references.push_back(ix[r]);
      row.top_distances.push_back(d[r]);
    }
  }

  // The hysteresis: one accepted match localises, lost_after misses in a row lose.
  void update_state(LocalizedFrame& row) {
    if (row.accepted) {
      if (state == LocalizerState::kLost) fixes.clear();
      state = LocalizerState::kLocalised;
      misses = 0;
      fixes.push_back({row.frame, row.reference});
      if (static_cast<int64_t>(fixes.size()) > 2 * seq_len) fixes.erase(fixes.begin());
    } else if (++misses >= options.lost_after) {
      state = LocalizerState::kLost;
    }
    row.state = state;
  }
};

Localizer::Localizer(const std::string& map_dir, const LocalizerOptions& options)
    : Localizer(std::make_shared<const LoadedMap>(load_map(map_dir)), options) {}

Localizer::Localizer(std::shared_ptr<const LoadedMap> map, const LocalizerOptions& options) {
  options.check("localize");
  impl_ = std::make_unique<Impl>(std::move(map), options);
  impl_->restart_window();
}

Localizer::~Localizer() = default;
Localizer::Localizer(Localizer&&) noexcept = default;
Localizer& Localizer::operator=(Localizer&&) noexcept = default;

LocalizedFrame Localizer::localize_image(const cv::Mat& image, const std::string& name, double time) {
  const auto start = std::chrono::steady_clock::now();
  const MapManifest& m = impl_->map->manifest;
  if (!impl_->told_resize && impl_->model.resizes(image)) {
    spdlog::info("{}: frames are {}x{}, the map's {}x{}: resized to the map's size", name, image.cols, image.rows,
                 m.input.width, m.input.height);
    impl_->told_resize = true;
  }
  const torch::Tensor input = impl_->model.input_of(image);
  const torch::Tensor embedded = impl_->model.embed(input.unsqueeze(0))[0];
  return impl_->localize(embedded, name, time, start);
}

LocalizedFrame Localizer::localize_descriptor(const float* values, int64_t dim, const std::string& name, double time) {
  const auto start = std::chrono::steady_clock::now();
  const MapManifest& m = impl_->map->manifest;
  if (dim != m.input.dim) {
    throw UserError(fmt::format("{}: a {}-D descriptor, the map takes {}-D", name, dim, m.input.dim));
  }
  const torch::Tensor row = torch::from_blob(const_cast<float*>(values), {1, dim}, torch::kFloat32);
  const torch::Tensor embedded = impl_->model.embed(row)[0];
  return impl_->localize(embedded, name, time, start);
}

LocalizedFrame Localizer::localize_embedded(const float* values, int64_t dim, const std::string& name, double time) {
  const auto start = std::chrono::steady_clock::now();
  if (dim != impl_->map->manifest.dim) {
    throw UserError(fmt::format("{}: a {}-D embedded row, the map's frames are {}-D", name, dim, impl_->map->manifest.dim));
  }
  const torch::Tensor row = torch::from_blob(const_cast<float*>(values), {dim}, torch::kFloat32);
  return impl_->localize(row, name, time, start);
}

LocalizedFrame Localizer::skip(const std::string& name, double time, const std::string& why) {
  LocalizedFrame row;
  row.frame = impl_->frames++;
  row.name = name;
  row.time = time;
  row.state = LocalizerState::kSkipped;
  row.error = why;
  impl_->restart_window();
  return row;
}

void Localizer::reset() { impl_->restart_window(); }

const MapManifest& Localizer::manifest() const { return impl_->map->manifest; }
const LocalizerOptions& Localizer::options() const { return impl_->options; }
double Localizer::threshold() const { return impl_->threshold; }

}  // namespace seqmatchnet
