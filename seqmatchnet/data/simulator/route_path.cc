#include "seqmatchnet/data/simulator/route_path.h"

#include <algorithm>
#include <cmath>

#include "seqmatchnet/data/simulator/field.h"

namespace seqmatchnet::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxHeadingDeviation = kPi / 3.0;  // keeps the route from turning back on itself
constexpr double kTurnLength = 150.0;               // metres between heading knots: city-block bends
constexpr double kHeadingSpread = 1.2;              // stddev of the knots before tanh: most turns are gentle
constexpr double kSpeedKnotLength = 40.0;           // metres between speed knots: accelerating, braking
constexpr double kLateralKnotLength = 25.0;         // metres between lateral knots: lane changes

}  // namespace

Route::Route(double length, Rng& rng) : length_(length) {
  // Bends are >= ~100 m in radius, so 25 cm samples are plenty; very long routes get coarser
  // samples to stay within ~10^6 of them.
  step_ = std::max(0.25, length / 1e6);
  const int64_t samples = static_cast<int64_t>(std::ceil(length / step_)) + 2;
  const double east0 = uniform(rng, 3.0e5, 7.0e5);  // a UTM-like origin, far from (0, 0)
  const double north0 = uniform(rng, 5.0e6, 6.0e6);
  const double base = uniform(rng, 0.0, 2.0 * kPi);
  const SmoothField bends(0.0, length + 2.0 * step_, kTurnLength, 1, kHeadingSpread, rng);
  const auto heading_at = [&](double s) { return base + kMaxHeadingDeviation * std::tanh(bends.evaluate(s)); };

  east_.resize(static_cast<size_t>(samples));
  north_.resize(static_cast<size_t>(samples));
  heading_.resize(static_cast<size_t>(samples));
  east_[0] = east0;
  north_[0] = north0;
  for (int64_t k = 0; k < samples; ++k) {
    const double s = static_cast<double>(k) * step_;
    heading_[k] = heading_at(s);
    if (k + 1 < samples) {  // midpoint rule: chord error O(step^3 * curvature^2), negligible
      const double mid = heading_at(s + 0.5 * step_);
      east_[k + 1] = east_[k] + step_ * std::cos(mid);
      north_[k + 1] = north_[k] + step_ * std::sin(mid);
    }
  }
}

void Route::position(double s, double lateral, double& east, double& north) const {
  const double u = std::clamp(s, 0.0, length_) / step_;
  const size_t i = std::min(static_cast<size_t>(u), east_.size() - 2);
  const double t = u - static_cast<double>(i);
  const double heading = (1.0 - t) * heading_[i] + t * heading_[i + 1];
  east = (1.0 - t) * east_[i] + t * east_[i + 1] - lateral * std::sin(heading);
  north = (1.0 - t) * north_[i] + t * north_[i + 1] + lateral * std::cos(heading);
}

std::vector<double> reference_arc_lengths(int64_t frames, double spacing) {
  std::vector<double> s(static_cast<size_t>(frames));
  for (int64_t k = 0; k < frames; ++k) s[k] = static_cast<double>(k) * spacing;
  return s;
}

int64_t query_frame_count(double route_length, double spacing, double offset) {
  return static_cast<int64_t>(std::floor((route_length - offset) / spacing + 1e-9)) + 1;
}

namespace {

// n arc lengths in [begin, end] at which the integral of rate(s) from `begin` reaches equal
// shares 0, 1 / (n - 1), ..., 1 of its total: sampling at a varying rate with the count fixed.
// rate must be positive; it is integrated with the midpoint rule over cells of ~`resolution`.
template <class Rate>
std::vector<double> equal_share_points(double begin, double end, int64_t n, double resolution, const Rate& rate) {
  if (n == 1) return {begin};
  const int64_t cells = std::max<int64_t>(1, static_cast<int64_t>(std::ceil((end - begin) / resolution)));
  const double cell = (end - begin) / static_cast<double>(cells);
  std::vector<double> cumulative(static_cast<size_t>(cells) + 1, 0.0);
  for (int64_t c = 0; c < cells; ++c) {
    cumulative[c + 1] = cumulative[c] + cell * rate(begin + (static_cast<double>(c) + 0.5) * cell);
  }
  std::vector<double> points;
  points.reserve(static_cast<size_t>(n));
  int64_t c = 0;
  for (int64_t k = 0; k < n; ++k) {
    const double target = cumulative.back() * static_cast<double>(k) / static_cast<double>(n - 1);
    while (c + 1 < cells && cumulative[c + 1] < target) ++c;
    const double within = std::clamp((target - cumulative[c]) / (cumulative[c + 1] - cumulative[c]), 0.0, 1.0);
    points.push_back(std::min(end, begin + (static_cast<double>(c) + within) * cell));
  }
  return points;
}

}  // namespace

QueryMotion drive_query(double route_length, double spacing, double speed_jitter, double offset,
                        double max_lateral, Rng& rng) {
  const SmoothField speed(0.0, route_length, kSpeedKnotLength, 1, 1.0, rng);
  const SmoothField drift(0.0, route_length, kLateralKnotLength, 1, 1.0, rng);
  // The frame rate varies (braking, accelerating), but the frame count is fixed: configured
  // splits fit the query for every seed, and its last frame lies at the route's end.
  const auto rate = [&](double s) { return 1.0 + speed_jitter * std::tanh(speed.evaluate(s)); };
  QueryMotion motion;
  motion.arc_length = equal_share_points(offset, route_length, query_frame_count(route_length, spacing, offset),
                                         spacing / 8.0, rate);
  for (const double s : motion.arc_length) motion.lateral.push_back(max_lateral * std::tanh(drift.evaluate(s)));
  return motion;
}

QueryMotion drive_query_at_speed(double route_length, double spacing, double speed_min, double speed_max,
                                 double offset, double max_lateral, Rng& rng) {
  const SmoothField speed(0.0, route_length, kSpeedKnotLength, 1, 1.0, rng);
  const SmoothField drift(0.0, route_length, kLateralKnotLength, 1, 1.0, rng);
  const auto velocity = [&](double s) {
    return speed_min + (speed_max - speed_min) * 0.5 * (1.0 + std::tanh(speed.evaluate(s)));
  };
  QueryMotion motion;
  for (double s = offset; s <= route_length + 1e-9; s += spacing * velocity(s)) {
    motion.arc_length.push_back(std::min(s, route_length));
    motion.lateral.push_back(max_lateral * std::tanh(drift.evaluate(s)));
  }
  return motion;
}

Matrix<double> frame_positions(const Route& route, const std::vector<double>& arc_length,
                               const std::vector<double>& lateral) {
  const int64_t n = static_cast<int64_t>(arc_length.size());
  Matrix<double> positions(n, 2);
  for (int64_t k = 0; k < n; ++k) {
    route.position(arc_length[k], lateral.empty() ? 0.0 : lateral[k], positions(k, 0), positions(k, 1));
  }
  return positions;
}

Matrix<int64_t> split_sequences(int64_t frames, int64_t count) {
  Matrix<int64_t> bounds(frames, 2);
  for (int64_t q = 0; q < count; ++q) {
    const int64_t start = q * frames / count;
    const int64_t end = (q + 1) * frames / count;
    for (int64_t k = start; k < end; ++k) {
      bounds(k, 0) = start;
      bounds(k, 1) = end;
    }
  }
  return bounds;
}

}  // namespace seqmatchnet::sim
