#include "seqmatchnet/data/simulator/random.h"

#include <cmath>

namespace seqmatchnet::sim {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kInv2Pow32 = 1.0 / 4294967296.0;

// SplitMix64 finaliser: spreads nearby (seed, stream) pairs over unrelated generator states.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Two independent standard normals from one 64-bit draw. 32-bit uniforms limit the tail to
// ~6.7 sigma, which no part of the simulator cares about.
void normal_pair(Rng& rng, double& a, double& b) {
  const uint64_t bits = rng();
  const double u1 = (static_cast<double>(bits >> 32) + 1.0) * kInv2Pow32;  // (0, 1]: log is finite
  const double u2 = static_cast<double>(bits & 0xFFFFFFFFULL) * kInv2Pow32;
  const double r = std::sqrt(-2.0 * std::log(u1));
  a = r * std::cos(kTwoPi * u2);
  b = r * std::sin(kTwoPi * u2);
}

template <typename T>
void fill_normal_impl(Rng& rng, double stddev, T* out, int64_t n) {
  int64_t i = 0;
  for (; i + 1 < n; i += 2) {
    double a, b;
    normal_pair(rng, a, b);
    out[i] = static_cast<T>(stddev * a);
    out[i + 1] = static_cast<T>(stddev * b);
  }
  if (i < n) {
    double a, b;
    normal_pair(rng, a, b);
    out[i] = static_cast<T>(stddev * a);
  }
}

}  // namespace

Rng make_stream(int64_t seed, Stream stream) {
  const uint64_t s = mix(mix(static_cast<uint64_t>(seed)) ^ static_cast<uint64_t>(stream));
  return Rng(s);
}

double uniform(Rng& rng) { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); }

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * uniform(rng); }

double Normal::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double a;
  normal_pair(rng_, a, spare_);
  has_spare_ = true;
  return a;
}

void fill_normal(Rng& rng, double stddev, float* out, int64_t n) { fill_normal_impl(rng, stddev, out, n); }
void fill_normal(Rng& rng, double stddev, double* out, int64_t n) { fill_normal_impl(rng, stddev, out, n); }

void fill_uniform_noise(Rng& rng, double stddev, float* out, int64_t n) {
  // U(-a, a) has variance a^2 / 3.
  const float scale = static_cast<float>(2.0 * std::sqrt(3.0) * stddev * kInv2Pow32);
  const float shift = static_cast<float>(std::sqrt(3.0) * stddev);
  for (int64_t i = 0; i < n; i += 2) {
    const uint64_t bits = rng();
    out[i] = static_cast<float>(bits >> 32) * scale - shift;
    if (i + 1 < n) out[i + 1] = static_cast<float>(bits & 0xFFFFFFFFULL) * scale - shift;
  }
}

}  // namespace seqmatchnet::sim
