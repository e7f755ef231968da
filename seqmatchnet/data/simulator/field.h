#pragma once
// A smooth random vector-valued function of arc length along the route.
//
// Everything in the simulator that varies "smoothly along the route" (heading, speed, place
// appearance, condition) is one of these: i.i.d. normal knots every `knot_spacing` metres,
// joined by a uniform cubic B-spline (C2, so no kinks) and rescaled pointwise to keep the
// variance of each component exactly stddev^2 everywhere, between knots as at them.

#include <cstdint>
#include <vector>

#include "seqmatchnet/data/simulator/random.h"

namespace seqmatchnet::sim {

class SmoothField {
 public:
  SmoothField() = default;

  // Covers arc lengths [begin, end] (values outside are clamped to the ends); `width`
  // components, each N(0, stddev^2) at every point. Draws all knots from `rng` here.
  SmoothField(double begin, double end, double knot_spacing, int64_t width, double stddev, Rng& rng);

  int64_t width() const { return width_; }

  // out[0..width) = the field at arc length s.
  void evaluate(double s, double* out) const;

  // The first component at s (for scalar fields).
  double evaluate(double s) const;

 private:
  // Index of the first of the four knots that shape the field at s, and their weights.
  int64_t locate(double s, double weights[4]) const;

  double begin_ = 0.0;
  double end_ = 0.0;
  double knot_spacing_ = 1.0;
  int64_t width_ = 0;
  int64_t segments_ = 0;      // spline segments between begin and end
  std::vector<double> knots_;  // (segments_ + 3) x width_, row-major
};

}  // namespace seqmatchnet::sim
