// The route simulator: shapes, determinism, geometry, sequence bounds, corruption, aliasing,
// option checking, and the calibration the rest of the product relies on (raw single-frame
// matching is hard, sequence matching helps, a linear map shared by both traversals helps more).

#include "seqmatchnet/data/simulator/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "seqmatchnet/common/error.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The configuration the test suite uses elsewhere: small and fast.
SimulatorOptions small_options() {
  SimulatorOptions o;
  o.dim = 64;
  o.reference_frames = 2000;
  return o;
}

// Everything but place appearance switched off, so that structure shows in raw distances.
SimulatorOptions clean_options() {
  SimulatorOptions o = small_options();
  o.noise = 0.05;
  o.condition_strength = 0.0;
  o.appearance_change = 0.0;
  o.distortion = 0.0;
  o.gain_jitter = 0.0;
  o.corrupt_prob = 0.0;
  o.aliasing = 0.0;
  return o;
}

RowMatrixXf to_eigen(const Matrix<float>& m) {
  return Eigen::Map<const RowMatrixXf>(m.values.data(), m.rows, m.cols);
}

double position_distance(const Matrix<double>& a, int64_t i, const Matrix<double>& b, int64_t j) {
  return std::hypot(a(i, 0) - b(j, 0), a(i, 1) - b(j, 1));
}

double descriptor_distance(const Matrix<float>& a, int64_t i, const Matrix<float>& b, int64_t j) {
  double d2 = 0.0;
  for (int64_t c = 0; c < a.cols; ++c) {
    const double diff = static_cast<double>(a(i, c)) - b(j, c);
    d2 += diff * diff;
  }
  return std::sqrt(d2);
}

// ---- Brute-force sequence matching, as the product evaluates it -----------------------------

// Start of the window of length L centred on each frame, shifted inward at its bound.
std::vector<int64_t> window_starts(const Matrix<int64_t>& bounds, int64_t L) {
  std::vector<int64_t> s(static_cast<size_t>(bounds.rows));
  for (int64_t i = 0; i < bounds.rows; ++i) {
    s[i] = std::clamp(i - L / 2, bounds(i, 0), bounds(i, 1) - L);
  }
  return s;
}

struct Retrieval {
  double recall_at_1 = 0.0;  // share of queries whose best reference frame is within the radius
  double far_share = 0.0;    // share of queries whose best reference frame is > 100 m away
};

// Rows of r and q must be unit-norm. Sequence distance: mean over t of ||r_{s_i+t} - q_{s_j+t}||.
Retrieval retrieve(const RowMatrixXf& r, const RowMatrixXf& q, const SimulatedTraversal& ref,
                   const SimulatedTraversal& query, int64_t L, double radius) {
  const Eigen::MatrixXf dist = (2.0f - 2.0f * (q * r.transpose()).array()).max(0.0f).sqrt().matrix();
  const std::vector<int64_t> sr = window_starts(ref.seq_bounds, L);
  const std::vector<int64_t> sq = window_starts(query.seq_bounds, L);
  int64_t correct = 0, far = 0;
  for (int64_t j = 0; j < q.rows(); ++j) {
    double best = std::numeric_limits<double>::infinity();
    int64_t best_i = -1;
    for (int64_t i = 0; i < r.rows(); ++i) {
      double d = 0.0;
      for (int64_t t = 0; t < L; ++t) d += dist(sq[j] + t, sr[i] + t);
      if (d < best) best = d, best_i = i;
    }
    const double error = position_distance(ref.positions, best_i, query.positions, j);
    correct += error <= radius;
    far += error > 100.0;
  }
  return {static_cast<double>(correct) / q.rows(), static_cast<double>(far) / q.rows()};
}

// The "oracle" linear map, fitted on both traversals and applied to both: centre, project out
// the top `rank` principal directions (where the condition component lives), re-normalise.
void remove_top_principal_directions(RowMatrixXf& r, RowMatrixXf& q, int64_t rank) {
  RowMatrixXf all(r.rows() + q.rows(), r.cols());
  all << r, q;
  const Eigen::RowVectorXf mean = all.colwise().mean();
  all.rowwise() -= mean;
  const Eigen::MatrixXd covariance = (all.transpose() * all).cast<double>() / static_cast<double>(all.rows());
  // Singular vectors of the (symmetric PSD) covariance, largest first.
  const Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner> svd(covariance, Eigen::ComputeFullV);
  const Eigen::MatrixXf top = svd.matrixV().leftCols(rank).cast<float>();
  const Eigen::MatrixXf projection = Eigen::MatrixXf::Identity(r.cols(), r.cols()) - top * top.transpose();
  r = (r.rowwise() - mean) * projection;
  q = (q.rowwise() - mean) * projection;
  r.rowwise().normalize();
  q.rowwise().normalize();
}

// ---- Determinism and shapes -------------------------------------------------------------------

template <typename T>
bool same_bytes(const Matrix<T>& a, const Matrix<T>& b) {
  return a.rows == b.rows && a.cols == b.cols &&
         std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(T)) == 0;
}

// The route of small_options(), and the route of the same options after `change`.
std::pair<SimulatedRoute, SimulatedRoute> simulate_before_and_after(void (*change)(SimulatorOptions&)) {
  SimulatorOptions o = small_options();
  SimulatedRoute before = simulate_route(o);
  change(o);
  return {std::move(before), simulate_route(o)};
}

TEST(SimulatorTest, SameSeedGivesIdenticalBytes) {
  const auto [a, b] = simulate_before_and_after([](SimulatorOptions&) {});
  EXPECT_TRUE(same_bytes(a.reference.descriptors, b.reference.descriptors));
  EXPECT_TRUE(same_bytes(a.reference.positions, b.reference.positions));
  EXPECT_TRUE(same_bytes(a.reference.seq_bounds, b.reference.seq_bounds));
  EXPECT_TRUE(same_bytes(a.query.descriptors, b.query.descriptors));
  EXPECT_TRUE(same_bytes(a.query.positions, b.query.positions));
  EXPECT_TRUE(same_bytes(a.query.seq_bounds, b.query.seq_bounds));
}

TEST(SimulatorTest, DifferentSeedGivesDifferentRoute) {
  const auto [a, b] = simulate_before_and_after([](SimulatorOptions& o) { o.seed = 2; });
  EXPECT_FALSE(same_bytes(a.reference.descriptors, b.reference.descriptors));
  EXPECT_FALSE(same_bytes(a.reference.positions, b.reference.positions));
  EXPECT_FALSE(same_bytes(a.query.positions, b.query.positions));
}

TEST(SimulatorTest, ChangingOneKnobKeepsOtherRandomStreams) {
  const auto [a, b] = simulate_before_and_after([](SimulatorOptions& o) { o.corrupt_prob = 0.3; });
  EXPECT_TRUE(same_bytes(a.reference.positions, b.reference.positions));
  EXPECT_TRUE(same_bytes(a.query.positions, b.query.positions));
  EXPECT_FALSE(same_bytes(a.query.descriptors, b.query.descriptors));
}

TEST(SimulatorTest, ShapesFollowOptions) {
  const SimulatorOptions o = small_options();
  const SimulatedRoute r = simulate_route(o);
  EXPECT_EQ(r.reference.descriptors.rows, o.reference_frames);
  EXPECT_EQ(r.reference.descriptors.cols, o.dim);
  EXPECT_EQ(r.query.descriptors.cols, o.dim);
  // The query drives the route minus the offset; its speed varies but its frame count does not.
  EXPECT_EQ(r.query.descriptors.rows, 1996);  // floor((3998 m - 7 m) / 2 m) + 1
  for (const int64_t seed : {int64_t{2}, int64_t{3}}) {
    SimulatorOptions other = o;
    other.seed = seed;
    EXPECT_EQ(simulate_route(other).query.descriptors.rows, 1996) << "seed " << seed;
  }
  for (const SimulatedTraversal* t : {&r.reference, &r.query}) {
    EXPECT_EQ(t->positions.rows, t->descriptors.rows);
    EXPECT_EQ(t->positions.cols, 2);
    EXPECT_EQ(t->seq_bounds.rows, t->descriptors.rows);
    EXPECT_EQ(t->seq_bounds.cols, 2);
  }
}

void expect_rows_normalised(const Matrix<float>& m) {
  for (int64_t i = 0; i < m.rows; ++i) {
    double norm2 = 0.0;
    for (int64_t c = 0; c < m.cols; ++c) norm2 += static_cast<double>(m(i, c)) * m(i, c);
    ASSERT_NEAR(std::sqrt(norm2), 1.0, 1e-5) << "row " << i;
  }
}

TEST(SimulatorTest, RowsAreL2NormalisedAtAnyDimension) {
  for (const int64_t dim : {int64_t{8}, int64_t{64}, int64_t{128}, int64_t{4096}}) {
    SimulatorOptions o;
    o.dim = dim;
    o.condition_rank = std::min<int64_t>(4, dim / 2);
    o.reference_frames = dim == 4096 ? 200 : 1000;
    o.corrupt_prob = 0.2;
    const SimulatedRoute r = simulate_route(o);
    EXPECT_EQ(r.reference.descriptors.cols, dim);
    expect_rows_normalised(r.reference.descriptors);
    expect_rows_normalised(r.query.descriptors);
  }
}

// ---- Geometry -----------------------------------------------------------------------------------

TEST(SimulatorTest, ReferenceFramesAreFrameSpacingApart) {
  for (const double spacing : {2.0, 5.0}) {
    SimulatorOptions o = small_options();
    o.frame_spacing = spacing;
    const Matrix<double> p = simulate_route(o).reference.positions;
    for (int64_t i = 1; i < p.rows; ++i) {
      ASSERT_NEAR(position_distance(p, i - 1, p, i), spacing, 0.01 * spacing) << "frame " << i;
    }
    // UTM-like coordinates, not a route around (0, 0).
    EXPECT_GT(std::abs(p(0, 0)), 1e5);
    EXPECT_GT(std::abs(p(0, 1)), 1e5);
  }
}

TEST(SimulatorTest, QueryFramesAreOffsetButAlwaysNearAReferenceFrame) {
  const SimulatorOptions o = small_options();
  const SimulatedRoute r = simulate_route(o);
  const Matrix<double>& ref = r.reference.positions;
  const Matrix<double>& query = r.query.positions;
  int64_t displaced = 0;
  for (int64_t k = 0; k < std::min(ref.rows, query.rows); ++k) {
    displaced += position_distance(ref, k, query, k) > o.frame_spacing;
  }
  EXPECT_GT(displaced, 0.9 * static_cast<double>(query.rows));
  for (int64_t j = 0; j < query.rows; ++j) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int64_t i = 0; i < ref.rows; ++i) nearest = std::min(nearest, position_distance(ref, i, query, j));
    ASSERT_LE(nearest, o.frame_spacing) << "query frame " << j;
  }
}

// ---- Sequence bounds ----------------------------------------------------------------------------

// Bounds hold their frame, are shared by all frames of a segment, and tile [0, N).
int64_t count_partition_segments(const Matrix<int64_t>& b) {
  int64_t segments = 0;
  int64_t expected_start = 0;
  for (int64_t i = 0; i < b.rows; ++i) {
    EXPECT_LE(b(i, 0), i);
    EXPECT_LT(i, b(i, 1));
    if (i == b(i, 0)) {
      EXPECT_EQ(b(i, 0), expected_start);
      expected_start = b(i, 1);
      ++segments;
    } else {
      EXPECT_EQ(b(i, 0), b(i - 1, 0));
      EXPECT_EQ(b(i, 1), b(i - 1, 1));
    }
  }
  EXPECT_EQ(expected_start, b.rows);
  return segments;
}

TEST(SimulatorTest, OneSequenceCoversTheWholeTraversal) {
  const SimulatedRoute r = simulate_route(small_options());
  for (const SimulatedTraversal* t : {&r.reference, &r.query}) {
    for (int64_t i = 0; i < t->seq_bounds.rows; ++i) {
      ASSERT_EQ(t->seq_bounds(i, 0), 0);
      ASSERT_EQ(t->seq_bounds(i, 1), t->seq_bounds.rows);
    }
  }
}

TEST(SimulatorTest, SequenceBoundsPartitionIntoNumSequences) {
  SimulatorOptions o = small_options();
  o.num_sequences = 7;
  const SimulatedRoute r = simulate_route(o);
  for (const SimulatedTraversal* t : {&r.reference, &r.query}) {
    EXPECT_EQ(count_partition_segments(t->seq_bounds), 7);
    for (int64_t i = 0; i < t->seq_bounds.rows; ++i) {
      ASSERT_GE(t->seq_bounds(i, 1) - t->seq_bounds(i, 0), 20);  // room for windows
    }
  }
}

// ---- Corruption and aliasing ---------------------------------------------------------------------

// Frames far from both neighbours: with noise and conditions off, neighbours 2 m apart look
// alike (distance ~0.2) and a corrupted frame looks like nothing nearby (~1.2).
int64_t count_outlier_frames(const Matrix<float>& d) {
  int64_t outliers = 0;
  for (int64_t i = 1; i + 1 < d.rows; ++i) {
    outliers += descriptor_distance(d, i, d, i - 1) > 0.8 && descriptor_distance(d, i, d, i + 1) > 0.8;
  }
  return outliers;
}

TEST(SimulatorTest, CorruptedFrameShareIsNearCorruptProb) {
  SimulatorOptions o = clean_options();
  EXPECT_EQ(count_outlier_frames(simulate_route(o).reference.descriptors), 0);
  const double p = 0.2;
  o.corrupt_prob = p;
  const SimulatedRoute r = simulate_route(o);
  // Outliers: the corrupted frames, plus clean frames both of whose neighbours are corrupted.
  const double expected = p + (1.0 - p) * p * p;
  for (const SimulatedTraversal* t : {&r.reference, &r.query}) {
    const double share = static_cast<double>(count_outlier_frames(t->descriptors)) / (t->descriptors.rows - 2);
    EXPECT_NEAR(share, expected, 0.03);  // ~3 standard deviations at N = 2000
  }
}

// Reference frames with a look-alike more than 100 m away.
int64_t count_far_look_alikes(const SimulatedTraversal& t) {
  int64_t frames = 0;
  for (int64_t i = 0; i < t.descriptors.rows; ++i) {
    for (int64_t j = 0; j < t.descriptors.rows; ++j) {
      if (position_distance(t.positions, i, t.positions, j) > 100.0 &&
          descriptor_distance(t.descriptors, i, t.descriptors, j) < 0.5) {
        ++frames;
        break;
      }
    }
  }
  return frames;
}

TEST(SimulatorTest, AliasingCreatesFarApartLookAlikes) {
  SimulatorOptions o = clean_options();
  EXPECT_EQ(count_far_look_alikes(simulate_route(o).reference), 0);
  o.aliasing = 0.25;
  const int64_t look_alikes = count_far_look_alikes(simulate_route(o).reference);
  // Copies cover ~25% of the route; their flat middle (and its sources) is several percent.
  EXPECT_GT(look_alikes, o.reference_frames / 20);
}

// ---- A query at another speed (query_speed_min/max) ---------------------------------------------

// Reference frames per query frame along the query (positions in frames: the distance along the
// route in frame spacings).
std::vector<double> query_steps(const SimulatorOptions& o) {
  const SimulatedRoute r = simulate_route(o);
  std::vector<double> steps;
  for (int64_t k = 1; k < r.query.positions.rows; ++k) steps.push_back(r.query.positions(k, 0) - r.query.positions(k - 1, 0));
  return steps;
}

TEST(SimulatorTest, AQueryAtAFixedSpeedAdvancesThatManyReferenceFramesPerFrame) {
  SimulatorOptions o = small_options();
  o.positions = "frames";
  o.query_speed_min = o.query_speed_max = 1.5;
  const std::vector<double> steps = query_steps(o);
  // (route - offset) / (1.5 spacing) steps: 1999 - 3.5 frames of route at 1.5 per step.
  EXPECT_EQ(static_cast<int64_t>(steps.size()), static_cast<int64_t>((1999.0 - 3.5) / 1.5));
  for (size_t k = 0; k + 1 < steps.size(); ++k) ASSERT_NEAR(steps[k], 1.5, 1e-9) << k;  // the last may be clipped
}

TEST(SimulatorTest, AQuerySpeedRangeVariesAlongTheRouteWithinIt) {
  SimulatorOptions o = small_options();
  o.positions = "frames";
  o.query_speed_min = 0.7;
  o.query_speed_max = 1.4;
  const std::vector<double> steps = query_steps(o);
  const auto [lo, hi] = std::minmax_element(steps.begin(), steps.end() - 1);
  EXPECT_GE(*lo, 0.7 - 1e-9);
  EXPECT_LE(*hi, 1.4 + 1e-9);
  EXPECT_LT(*lo, 0.85);  // both ends of the range are approached somewhere on a 4 km route
  EXPECT_GT(*hi, 1.25);
  // Smooth: neighbouring steps differ by far less than the range.
  for (size_t k = 1; k + 1 < steps.size(); ++k) ASSERT_LT(std::abs(steps[k] - steps[k - 1]), 0.1) << k;
  // Off by default: the query has as many frames as the reference minus the offset, as before.
  EXPECT_EQ(simulate_route(small_options()).query.positions.rows, 1996);
}

TEST(SimulatorTest, QuerySpeedRangeRejectsBadValuesNamingTheKey) {
  SimulatorOptions o;
  o.query_speed_max = 1.2;  // min 0: not a speed
  EXPECT_TRUE(test::contains(test::error_of([&] { o.check("data.synthetic"); }), "data.synthetic.query_speed_min: expected"));
  o.query_speed_min = 1.5;  // above max
  EXPECT_TRUE(test::contains(test::error_of([&] { o.check("data.synthetic"); }), "data.synthetic.query_speed_max: expected"));
  o.query_speed_max = std::nan("");
  EXPECT_TRUE(test::contains(test::error_of([&] { o.check("data.synthetic"); }), "data.synthetic.query_speed_max: expected"));
}

// ---- Option checking ----------------------------------------------------------------------------

template <typename T>
void expect_rejected(const std::string& key, T SimulatorOptions::*field, T bad) {
  SimulatorOptions o;
  o.*field = bad;
  try {
    o.check("data.synthetic");
    ADD_FAILURE() << key << " = " << bad << " was accepted";
  } catch (const UserError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("data.synthetic." + key + ": expected ", 0), 0u) << message;
    EXPECT_NE(message.find(", got "), std::string::npos) << message;
  }
}

TEST(SimulatorTest, CheckAcceptsDefaults) {
  EXPECT_NO_THROW(SimulatorOptions().check("data.synthetic"));
  EXPECT_NO_THROW(small_options().check("data.synthetic"));
}

TEST(SimulatorTest, CheckRejectsEachBadValueNamingItsKey) {
  using O = SimulatorOptions;
  expect_rejected<int64_t>("reference_frames", &O::reference_frames, 5);
  expect_rejected<int64_t>("dim", &O::dim, 1);
  expect_rejected<int64_t>("latent_dim", &O::latent_dim, 1);
  expect_rejected<int64_t>("latent_dim", &O::latent_dim, 5000);
  expect_rejected<double>("frame_spacing", &O::frame_spacing, 0.0);
  expect_rejected<double>("frame_spacing", &O::frame_spacing, std::nan(""));
  expect_rejected<double>("speed_jitter", &O::speed_jitter, 0.95);
  expect_rejected<double>("query_offset", &O::query_offset, -1.0);
  expect_rejected<double>("query_offset", &O::query_offset, 3000.0);  // > route length / 2
  expect_rejected<double>("lateral_offset", &O::lateral_offset, 0.6);
  expect_rejected<double>("appearance_length", &O::appearance_length, 0.1);
  expect_rejected<double>("aliasing", &O::aliasing, 0.6);
  expect_rejected<double>("alias_length", &O::alias_length, 0.0);
  expect_rejected<double>("alias_similarity", &O::alias_similarity, 1.1);
  expect_rejected<int64_t>("condition_rank", &O::condition_rank, 33);  // > min(128, 64) / 2
  expect_rejected<int64_t>("condition_rank", &O::condition_rank, -1);
  expect_rejected<double>("condition_strength", &O::condition_strength, -0.5);
  expect_rejected<double>("city_condition_share", &O::city_condition_share, 1.5);
  expect_rejected<double>("condition_length", &O::condition_length, 0.2);
  expect_rejected<double>("appearance_change", &O::appearance_change, -0.1);
  expect_rejected<double>("distortion", &O::distortion, 1.5);
  expect_rejected<double>("gain_jitter", &O::gain_jitter, -1.0);
  expect_rejected<double>("noise", &O::noise, std::numeric_limits<double>::infinity());
  expect_rejected<double>("corrupt_prob", &O::corrupt_prob, 1.5);
  expect_rejected<int64_t>("num_sequences", &O::num_sequences, 0);
  expect_rejected<int64_t>("num_sequences", &O::num_sequences, 151);  // > 3000 / 20
}

TEST(SimulatorTest, CheckMessageReadsAsDocumented) {
  SimulatorOptions o;
  o.dim = 1;
  try {
    o.check("data.synthetic");
    FAIL() << "dim = 1 was accepted";
  } catch (const UserError& e) {
    EXPECT_STREQ(e.what(), "data.synthetic.dim: expected an integer in [2, 16384], got 1");
  }
}

TEST(SimulatorTest, SimulateRouteChecksItsOptions) {
  SimulatorOptions o = small_options();
  o.corrupt_prob = -0.1;
  EXPECT_THROW(simulate_route(o), UserError);
}

// Every key once, in declaration order, with the types the config reader understands.
struct KeyCollector {
  std::vector<std::string> keys;
  void operator()(const char* key, int64_t&) { keys.emplace_back(key); }
  void operator()(const char* key, double&) { keys.emplace_back(key); }
  void operator()(const char* key, std::string&) { keys.emplace_back(key); }
};

// Cities of one world share the descriptor space: the same world_seed gives the same embedding,
// so descriptors of two routes are comparable; positions can be 1-D frames along the route.
TEST(SimulatorTest, WorldSeedSharesTheDescriptorSpaceAndFramesGiveOneDPositions) {
  SimulatorOptions a;
  a.reference_frames = 200;
  a.dim = 64;
  a.latent_dim = 8;
  a.noise = 0;
  a.corrupt_prob = 0;
  a.world_seed = 77;
  SimulatorOptions b = a;
  b.seed = 2;
  SimulatorOptions c = b;
  c.world_seed = 78;
  // Share of b's (or c's) energy inside the top latent_dim principal directions of a's frames.
  const auto shared_energy = [](const Matrix<float>& basis, const Matrix<float>& x) {
    Eigen::MatrixXd B(basis.rows, basis.cols), X(x.rows, x.cols);
    for (int64_t i = 0; i < basis.rows; ++i)
      for (int64_t j = 0; j < basis.cols; ++j) B(i, j) = basis(i, j);
    for (int64_t i = 0; i < x.rows; ++i)
      for (int64_t j = 0; j < x.cols; ++j) X(i, j) = x(i, j);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(B, Eigen::ComputeThinV);
    const Eigen::MatrixXd top = svd.matrixV().leftCols(8);
    return (X * top).squaredNorm() / X.squaredNorm();
  };
  const SimulatedRoute ra = simulate_route(a), rb = simulate_route(b), rc = simulate_route(c);
  const double same_world = shared_energy(ra.reference.descriptors, rb.reference.descriptors);
  const double other_world = shared_energy(ra.reference.descriptors, rc.reference.descriptors);
  EXPECT_GT(same_world, 0.6);
  EXPECT_LT(other_world, 0.5 * same_world);

  a.positions = "frames";
  const SimulatedRoute frames = simulate_route(a);
  ASSERT_EQ(frames.reference.positions.cols, 1);
  EXPECT_DOUBLE_EQ(frames.reference.positions(10, 0), 10.0);
  a.positions = "feet";
  EXPECT_THROW(simulate_route(a), UserError);
}

// Two cities of one world: B's condition lies in A's condition subspace only as far as
// city_condition_share leaves it there. The condition dominates (strength 4, nothing else
// varies but place appearance), so A's top principal directions are its condition subspace
// (shared + its own); the share of B's query-minus-reference energy they hold is what a map
// learnt on A could remove from B.
TEST(SimulatorTest, CityConditionShareKeepsPartOfACitysConditionOutOfTheSharedSubspace) {
  const auto removable_share = [](double city_share) {
    SimulatorOptions a = clean_options();
    a.condition_strength = 4.0;
    a.condition_length = 20.0;
    a.world_seed = 500;
    a.city_condition_share = city_share;
    SimulatorOptions b = a;
    b.seed = 2;
    const SimulatedRoute ra = simulate_route(a), rb = simulate_route(b);
    RowMatrixXf all_a(ra.reference.descriptors.rows + ra.query.descriptors.rows, a.dim);
    all_a << to_eigen(ra.reference.descriptors), to_eigen(ra.query.descriptors);
    all_a.rowwise() -= all_a.colwise().mean();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(all_a.cast<double>(), Eigen::ComputeThinV);
    const Eigen::MatrixXd top = svd.matrixV().leftCols(2 * a.condition_rank);
    // B's condition change between traversals: query frame minus the reference frame nearest
    // along the route (place appearance nearly cancels: clean_options, 2 m apart at most).
    const int64_t n = std::min<int64_t>(rb.query.descriptors.rows, 1500);
    Eigen::MatrixXd diff(n, b.dim);
    for (int64_t j = 0; j < n; ++j) {
      int64_t best = 0;
      for (int64_t i = 1; i < rb.reference.positions.rows; ++i)
        if (position_distance(rb.reference.positions, i, rb.query.positions, j) <
            position_distance(rb.reference.positions, best, rb.query.positions, j))
          best = i;
      for (int64_t c = 0; c < b.dim; ++c)
        diff(j, c) = static_cast<double>(rb.query.descriptors(j, c)) - rb.reference.descriptors(best, c);
    }
    return (diff * top).squaredNorm() / diff.squaredNorm();
  };
  const double shared_only = removable_share(0.0);
  const double half_own = removable_share(0.5);
  RecordProperty("removable_share_0", std::to_string(shared_only));
  RecordProperty("removable_share_0.5", std::to_string(half_own));
  EXPECT_GT(shared_only, 0.8);
  EXPECT_LT(half_own, shared_only - 0.25);

  // In a world of its own (world_seed 0 = seed) the share changes nothing.
  SimulatorOptions own = small_options();
  own.city_condition_share = 0.0;
  const SimulatedRoute x = simulate_route(own);
  own.city_condition_share = 0.9;
  const SimulatedRoute y = simulate_route(own);
  EXPECT_EQ(x.query.descriptors.values, y.query.descriptors.values);
  own.city_condition_share = 1.5;
  EXPECT_THROW(simulate_route(own), UserError);
}

TEST(SimulatorTest, VisitFieldsListsEveryKeyOnce) {
  SimulatorOptions o;
  KeyCollector c;
  o.visit_fields(c);
  const std::set<std::string> unique(c.keys.begin(), c.keys.end());
  EXPECT_EQ(unique.size(), c.keys.size());
  for (const char* key : {"seed", "reference_frames", "dim", "frame_spacing", "speed_jitter", "query_offset",
                          "appearance_length", "aliasing", "condition_rank", "condition_strength", "distortion",
                          "gain_jitter", "noise", "corrupt_prob", "num_sequences", "world_seed", "positions"}) {
    EXPECT_EQ(unique.count(key), 1u) << key;
  }
}

// ---- Calibration ----------------------------------------------------------------------------------

// On the test configuration, for two seeds:
//  (a) raw single-frame Recall@1 is low but not hopeless;
//  (b) raw sequence matching (L = 5) is clearly better, but far from solved;
//  (c) a linear map shared by both traversals (projecting out the condition subspace) leaves a
//      lot to gain over raw sequence matching: the headroom a learnt transform can take;
//  (d) single-frame errors include gross ones (aliasing, conditions): > 100 m off.
TEST(SimulatorTest, CalibrationLeavesRoomForSequencesAndLearning) {
  for (const int64_t seed : {int64_t{1}, int64_t{2}}) {
    SimulatorOptions o = small_options();
    o.seed = seed;
    const SimulatedRoute route = simulate_route(o);
    RowMatrixXf r = to_eigen(route.reference.descriptors);
    RowMatrixXf q = to_eigen(route.query.descriptors);
    const double radius = 2.0 * o.frame_spacing;
    const Retrieval single = retrieve(r, q, route.reference, route.query, 1, radius);
    const Retrieval sequence = retrieve(r, q, route.reference, route.query, 5, radius);
    remove_top_principal_directions(r, q, o.condition_rank);
    const Retrieval oracle = retrieve(r, q, route.reference, route.query, 5, radius);
    RecordProperty("seed" + std::to_string(seed) + "_raw_L1", std::to_string(single.recall_at_1));
    RecordProperty("seed" + std::to_string(seed) + "_raw_L5", std::to_string(sequence.recall_at_1));
    RecordProperty("seed" + std::to_string(seed) + "_oracle_L5", std::to_string(oracle.recall_at_1));

    EXPECT_GE(single.recall_at_1, 0.15) << "seed " << seed;                          // (a)
    EXPECT_LE(single.recall_at_1, 0.45) << "seed " << seed;
    EXPECT_GE(sequence.recall_at_1, single.recall_at_1 + 0.15) << "seed " << seed;  // (b)
    EXPECT_LE(sequence.recall_at_1, 0.8) << "seed " << seed;
    EXPECT_GE(oracle.recall_at_1, sequence.recall_at_1 + 0.1) << "seed " << seed;   // (c)
    EXPECT_GT(single.far_share, 0.05) << "seed " << seed;                           // (d)
  }
}

}  // namespace
}  // namespace seqmatchnet
