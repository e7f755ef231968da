#pragma once
// Appearance model of the simulator: what a frame at arc length s looks like in a traversal.
//
// Latent space (K = min(latent_dim, dim) dimensions, place appearance of norm ~1):
//   z = place(s) + condition_t(s) + change_t(s) + noise
// for a frame at arc length s of traversal t; with probability corrupt_prob, z is then mostly
// replaced by a random vector of the same typical norm.
// Descriptor space (D = dim):
//   reference: x = normalise(A z + sensor noise)
//   query:     x = normalise(g .* (A (I + E) z) + sensor noise)
// with A a random D x K embedding with orthonormal columns, E a random K x K distortion and
// g per-dimension gains. Only the query is distorted: the reference is the map, the query the
// "other condition" that a shared learnt transform has to bring closer.

#include <cstddef>  // size_t, used by common/matrix.h
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/simulator/simulator.h"
#include "seqmatchnet/data/simulator/field.h"
#include "seqmatchnet/data/simulator/random.h"

namespace seqmatchnet::sim {

// A stretch [destination, destination + length) that looks like [source, source + length).
struct AliasStretch {
  double destination = 0.0;
  double source = 0.0;
  double length = 0.0;
};

// Place appearance along the route, shared by both traversals: a smooth field, overwritten on
// look-alike stretches by a blend that leans towards a copy of a distant stretch.
class PlaceModel {
 public:
  PlaceModel(const SimulatorOptions& options, int64_t latent, Rng& place_rng, Rng& alias_rng);

  // out[0..latent) = appearance at arc length s (norm ~1).
  void evaluate(double s, double* out) const;

 private:
  void place_stretches(const SimulatorOptions& options, Rng& rng);
  const AliasStretch* stretch_at(double s) const;  // nullptr outside every stretch

  int64_t latent_;
  double similarity_;
  SmoothField base_;
  std::vector<AliasStretch> stretches_;  // sorted by destination, disjoint
};

// How one traversal's conditions change its frames, on top of the shared place appearance:
//  * a large smooth component in a low-rank subspace shared by both traversals (illumination
//    and season change the same aspects of the image), with coefficients drawn independently
//    per traversal, drifting every condition_length metres: what a linear map can project out;
//  * a smaller full-rank component, drawn per traversal, changing as fast as places do
//    (objects moved, vegetation): what no linear map can undo.
//  * optionally, a second low-rank component in a subspace of the city's own (see
//    SimulatorOptions::city_condition_share): what a map learnt in another city leaves in.
class ConditionModel {
 public:
  // basis: K x condition_rank, orthonormal columns; strength: relative norm of the component in
  // it (condition_strength, less the city's own share).
  ConditionModel(const Eigen::MatrixXd& basis, double strength, const SimulatorOptions& options, Rng& rng);

  // Adds the component in the city's own subspace (K x condition_rank, orthonormal columns),
  // of relative norm `strength`, drifting as the shared one does; its draws come from `rng`
  // alone, so the other components are unchanged by it.
  void add_city_part(const Eigen::MatrixXd& city_basis, double strength, const SimulatorOptions& options, Rng& rng);

  // out[0..K) += condition at arc length s.
  void add(double s, double* out) const;

 private:
  Eigen::MatrixXd basis_;
  SmoothField coefficients_;       // condition_rank components
  SmoothField change_;             // K components
  Eigen::MatrixXd city_basis_;     // K x condition_rank, or empty
  SmoothField city_coefficients_;  // condition_rank components, when city_basis_ is set
};

// A random rows x cols matrix with orthonormal columns (cols <= rows).
Eigen::MatrixXd random_orthonormal(int64_t rows, int64_t cols, Rng& rng);

// [N, K] latent vectors of frames at the given arc lengths.
Eigen::MatrixXd latent_frames(const std::vector<double>& arc_length, const PlaceModel& place,
                              const ConditionModel& condition, const SimulatorOptions& options, Rng& noise_rng,
                              Rng& corruption_rng);

// [N, D] descriptors: rows of normalise(latents * embedding^T + sensor noise). embedding is
// D x K (the query's already carries its distortion and gains). Sensor noise is i.i.d.
// uniform per dimension with total norm ~sensor_noise: it makes descriptors full-rank; its
// shape does not matter.
Matrix<float> render_descriptors(const Eigen::MatrixXd& latents, const Eigen::MatrixXd& embedding,
                                 double sensor_noise, Rng& noise_rng);

// The query's D x K embedding: diag(gains) * A * (I + E).
Eigen::MatrixXd distorted_embedding(const Eigen::MatrixXd& embedding, const SimulatorOptions& options, Rng& rng);

}  // namespace seqmatchnet::sim
