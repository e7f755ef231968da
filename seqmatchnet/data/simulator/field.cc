#include "seqmatchnet/data/simulator/field.h"

#include <algorithm>
#include <cmath>

namespace seqmatchnet::sim {

SmoothField::SmoothField(double begin, double end, double knot_spacing, int64_t width, double stddev, Rng& rng)
    : begin_(begin), end_(std::max(begin, end)), knot_spacing_(knot_spacing), width_(width) {
  segments_ = std::max<int64_t>(1, static_cast<int64_t>(std::ceil((end_ - begin_) / knot_spacing_)));
  knots_.resize(static_cast<size_t>((segments_ + 3) * width_));
  fill_normal(rng, stddev, knots_.data(), static_cast<int64_t>(knots_.size()));
}

int64_t SmoothField::locate(double s, double w[4]) const {
  const double u = (std::clamp(s, begin_, end_) - begin_) / knot_spacing_;
  const int64_t i = std::min<int64_t>(segments_ - 1, static_cast<int64_t>(u));
  const double t = u - static_cast<double>(i);
  const double t2 = t * t, t3 = t2 * t, m = 1.0 - t;
  w[0] = m * m * m / 6.0;
  w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  w[3] = t3 / 6.0;
  // The B-spline of i.i.d. knots has variance sum(w^2) (between 0.46 and 0.5 of the knots'):
  // dividing by its root makes the variance constant along the route.
  const double norm = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
  for (int k = 0; k < 4; ++k) w[k] /= norm;
  return i;
}

void SmoothField::evaluate(double s, double* out) const {
  double w[4];
  const int64_t first = locate(s, w);
  const double* k0 = knots_.data() + first * width_;
  for (int64_t c = 0; c < width_; ++c) {
    out[c] = w[0] * k0[c] + w[1] * k0[c + width_] + w[2] * k0[c + 2 * width_] + w[3] * k0[c + 3 * width_];
  }
}

double SmoothField::evaluate(double s) const {
  double w[4];
  const int64_t first = locate(s, w);
  const double* k0 = knots_.data() + first * width_;
  return w[0] * k0[0] + w[1] * k0[width_] + w[2] * k0[2 * width_] + w[3] * k0[3 * width_];
}

}  // namespace seqmatchnet::sim
