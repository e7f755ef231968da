#pragma once
// Random numbers for the route simulator.
//
// The simulator draws from several independent streams (route, appearance, noise, ...), each a
// std::mt19937_64 seeded from the user's seed and a fixed stream id. Changing one knob (say
// corrupt_prob) therefore leaves everything drawn from the other streams unchanged.
// Uniform and normal variates are computed here rather than with std::*_distribution, whose
// algorithms are implementation-defined and, for normals, slow: a 4096-D route of 15000 frames
// needs ~10^8 normals.

#include <cstdint>
#include <random>

namespace seqmatchnet::sim {

using Rng = std::mt19937_64;

// Ids of the simulator's random streams; never renumber (it would change every simulated route).
enum class Stream : uint64_t {
  kRoute = 1,
  kQueryMotion = 2,
  kPlace = 3,
  kAliasing = 4,
  kConditionBasis = 5,
  kReferenceCondition = 6,
  kQueryCondition = 7,
  kEmbedding = 8,
  kQueryDistortion = 9,
  kReferenceNoise = 10,
  kQueryNoise = 11,
  kReferenceCorruption = 12,
  kQueryCorruption = 13,
  kCityConditionBasis = 14,
  kReferenceCityCondition = 15,
  kQueryCityCondition = 16,
};

// The generator of one stream of the route simulated from `seed`.
Rng make_stream(int64_t seed, Stream stream);

// Uniform in [0, 1).
double uniform(Rng& rng);

// Uniform in [lo, hi).
double uniform(Rng& rng, double lo, double hi);

// Standard normal variates (Box-Muller, two per 64-bit draw).
class Normal {
 public:
  explicit Normal(Rng& rng) : rng_(rng) {}
  double operator()();

 private:
  Rng& rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// out[0..n) = stddev * N(0, 1), drawn in order.
void fill_normal(Rng& rng, double stddev, float* out, int64_t n);
void fill_normal(Rng& rng, double stddev, double* out, int64_t n);

// out[0..n) = zero-mean uniform variates with standard deviation `stddev`, two per 64-bit draw:
// much cheaper than normals, for noise whose shape washes out when summed over many dimensions.
void fill_uniform_noise(Rng& rng, double stddev, float* out, int64_t n);

}  // namespace seqmatchnet::sim
