#include "seqmatchnet/data/simulator/appearance.h"

#include <algorithm>
#include <cmath>

namespace seqmatchnet::sim {

namespace {

// Look-alike stretches copy from at least this far along the route (>= 100 m in space, as
// the route never bends back by more than 60 degrees), so aliasing errors are gross errors.
constexpr double kMinAliasSeparation = 200.0;
// Share of a look-alike stretch at each end over which the copy fades in and out.
constexpr double kAliasTaper = 0.25;
// A corrupted frame keeps this much of its own latent vector.
constexpr double kCorruptKeep = 0.3;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Typical latent norm of an uncorrupted frame: its components are independent.
double typical_latent_norm(const SimulatorOptions& o) {
  return std::sqrt(1.0 + o.condition_strength * o.condition_strength + o.appearance_change * o.appearance_change +
                   o.noise * o.noise);
}

}  // namespace

PlaceModel::PlaceModel(const SimulatorOptions& options, int64_t latent, Rng& place_rng, Rng& alias_rng)
    : latent_(latent), similarity_(options.alias_similarity) {
  // Components N(0, 1/K): place appearance has norm ~1 whatever K is.
  base_ = SmoothField(0.0, options.route_length(), options.appearance_length, latent,
                      1.0 / std::sqrt(static_cast<double>(latent)), place_rng);
  place_stretches(options, alias_rng);
}

// One stretch per slot of alias_length / aliasing metres, at a random place within it: the
// copies cover ~aliasing of the route, spread evenly, never overlapping.
void PlaceModel::place_stretches(const SimulatorOptions& options, Rng& rng) {
  if (options.aliasing <= 0.0) return;
  const double route = options.route_length();
  const double slot = options.alias_length / options.aliasing;
  const double separation = std::min(kMinAliasSeparation, route / 4.0);
  for (double slot_start = 0.0; slot_start + slot <= route; slot_start += slot) {
    AliasStretch a;
    a.length = std::min(slot, options.alias_length * uniform(rng, 0.5, 1.5));
    a.destination = slot_start + uniform(rng) * (slot - a.length);
    // Source uniform over [0, route - length] minus (destination +- separation).
    const double before = std::max(0.0, a.destination - separation);
    const double after_begin = a.destination + separation;
    const double after = std::max(0.0, route - a.length - after_begin);
    if (before + after <= 0.0) continue;
    const double u = uniform(rng) * (before + after);
    a.source = u < before ? u : after_begin + (u - before);
    stretches_.push_back(a);
  }
}

const AliasStretch* PlaceModel::stretch_at(double s) const {
  auto it = std::upper_bound(stretches_.begin(), stretches_.end(), s,
                             [](double v, const AliasStretch& a) { return v < a.destination; });
  if (it == stretches_.begin()) return nullptr;
  --it;
  return s < it->destination + it->length ? &*it : nullptr;
}

void PlaceModel::evaluate(double s, double* out) const {
  base_.evaluate(s, out);
  const AliasStretch* a = stretch_at(s);
  if (a == nullptr) return;
  const double u = s - a->destination;
  const double ramp = kAliasTaper * a->length;
  const double weight = similarity_ * smoothstep(std::min(u, a->length - u) / ramp);
  // cos/sin-style blend of two independent unit-variance fields keeps the variance at 1; the
  // stretch's own appearance is what keeps it from being an exact copy.
  std::vector<double> copy(static_cast<size_t>(latent_));
  base_.evaluate(a->source + u, copy.data());
  const double own = std::sqrt(1.0 - weight * weight);
  for (int64_t c = 0; c < latent_; ++c) out[c] = own * out[c] + weight * copy[c];
}

ConditionModel::ConditionModel(const Eigen::MatrixXd& basis, double strength, const SimulatorOptions& options,
                               Rng& rng)
    : basis_(basis) {
  const int64_t rank = basis.cols();
  const int64_t latent = basis.rows();
  if (rank > 0) {
    coefficients_ = SmoothField(0.0, options.route_length(), options.condition_length, rank,
                                strength / std::sqrt(static_cast<double>(rank)), rng);
  }
  change_ = SmoothField(0.0, options.route_length(), options.appearance_length, latent,
                        options.appearance_change / std::sqrt(static_cast<double>(latent)), rng);
}

void ConditionModel::add_city_part(const Eigen::MatrixXd& city_basis, double strength,
                                   const SimulatorOptions& options, Rng& rng) {
  const int64_t rank = city_basis.cols();
  if (rank == 0) return;
  city_basis_ = city_basis;
  city_coefficients_ = SmoothField(0.0, options.route_length(), options.condition_length, rank,
                                   strength / std::sqrt(static_cast<double>(rank)), rng);
}

void ConditionModel::add(double s, double* out) const {
  const int64_t latent = basis_.rows();
  Eigen::Map<Eigen::VectorXd> z(out, latent);
  Eigen::VectorXd v(latent);
  change_.evaluate(s, v.data());
  z += v;
  const int64_t rank = basis_.cols();
  if (rank == 0) return;
  coefficients_.evaluate(s, v.data());
  z += basis_ * v.head(rank);
  if (city_basis_.cols() == 0) return;
  city_coefficients_.evaluate(s, v.data());
  z += city_basis_ * v.head(city_basis_.cols());
}

// CholeskyQR2 (Q = G R^-1 with R^T R = G^T G, done twice for accuracy): orthonormal to ~1e-14
// for Gaussian G, and, unlike Eigen's Householder Q, free of GCC false-positive warnings.
Eigen::MatrixXd random_orthonormal(int64_t rows, int64_t cols, Rng& rng) {
  Eigen::MatrixXd q(rows, cols);
  fill_normal(rng, 1.0, q.data(), rows * cols);
  if (cols == 0) return q;
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::LLT<Eigen::MatrixXd> llt(q.transpose() * q);
    llt.matrixU().solveInPlace<Eigen::OnTheRight>(q);
  }
  return q;
}

Eigen::MatrixXd latent_frames(const std::vector<double>& arc_length, const PlaceModel& place,
                              const ConditionModel& condition, const SimulatorOptions& options, Rng& noise_rng,
                              Rng& corruption_rng) {
  const int64_t n = static_cast<int64_t>(arc_length.size());
  const int64_t k = std::min(options.latent_dim, options.dim);
  const double component = 1.0 / std::sqrt(static_cast<double>(k));  // stddev giving norm ~1
  const double typical = typical_latent_norm(options);
  // Row-major so that each frame's latent vector is contiguous while it is built.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> z(n, k);
  Eigen::VectorXd extra(k);
  for (int64_t i = 0; i < n; ++i) {
    double* row = z.row(i).data();
    place.evaluate(arc_length[i], row);
    condition.add(arc_length[i], row);
    fill_normal(noise_rng, options.noise * component, extra.data(), k);
    z.row(i) += extra.transpose();
    if (uniform(corruption_rng) < options.corrupt_prob) {
      fill_normal(corruption_rng, typical * component, extra.data(), k);
      z.row(i) = kCorruptKeep * z.row(i) + std::sqrt(1.0 - kCorruptKeep * kCorruptKeep) * extra.transpose();
    }
  }
  return z;
}

Matrix<float> render_descriptors(const Eigen::MatrixXd& latents, const Eigen::MatrixXd& embedding,
                                 double sensor_noise, Rng& noise_rng) {
  using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int64_t n = latents.rows();
  const int64_t d = embedding.rows();
  Matrix<float> out(n, d);
  Eigen::Map<RowMatrixXf> x(out.values.data(), n, d);
  // One float GEMM over all frames, O(N * D * K); a row-major right-hand side keeps the
  // output row-major writes streaming (4x faster than column-major for K << D).
  const RowMatrixXf z = latents.cast<float>();
  const RowMatrixXf et = embedding.transpose().cast<float>();
  x.noalias() = z * et;
  std::vector<float> noise(static_cast<size_t>(d));
  const double per_dim = sensor_noise / std::sqrt(static_cast<double>(d));
  for (int64_t i = 0; i < n; ++i) {
    float* row = out.row(i);
    fill_uniform_noise(noise_rng, per_dim, noise.data(), d);
    double norm2 = 0.0;
    for (int64_t c = 0; c < d; ++c) {
      row[c] += noise[c];
      norm2 += static_cast<double>(row[c]) * row[c];
    }
    const float inv = norm2 > 0.0 ? static_cast<float>(1.0 / std::sqrt(norm2)) : 1.0f;
    for (int64_t c = 0; c < d; ++c) row[c] *= inv;
  }
  return out;
}

Eigen::MatrixXd distorted_embedding(const Eigen::MatrixXd& embedding, const SimulatorOptions& options, Rng& rng) {
  const int64_t d = embedding.rows();
  const int64_t k = embedding.cols();
  // E with entries N(0, distortion^2 / K): |E z| ~ distortion * |z| for any z.
  Eigen::MatrixXd e(k, k);
  fill_normal(rng, options.distortion / std::sqrt(static_cast<double>(k)), e.data(), k * k);
  e += Eigen::MatrixXd::Identity(k, k);
  Eigen::VectorXd log_gain(d);
  fill_normal(rng, options.gain_jitter, log_gain.data(), d);
  return log_gain.array().exp().matrix().asDiagonal() * (embedding * e);
}

}  // namespace seqmatchnet::sim
