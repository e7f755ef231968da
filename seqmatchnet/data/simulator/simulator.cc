#include "seqmatchnet/data/simulator/simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "seqmatchnet/data/simulator/appearance.h"
#include "seqmatchnet/data/simulator/random.h"
#include "seqmatchnet/data/simulator/route_path.h"

namespace seqmatchnet {

namespace {

// Sensor noise (in all D dimensions, unlike the latent noise) relative to `noise`: enough to
// make descriptors full-rank, too little to matter for matching.
constexpr double kSensorNoiseShare = 0.25;

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

void require_integer(int64_t value, int64_t lo, int64_t hi, const std::string& prefix, const std::string& key,
                     const std::string& range_text = "") {
  const std::string range = range_text.empty() ? "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]" : range_text;
  require(value >= lo && value <= hi, prefix, key, "an integer in " + range + ", got " + std::to_string(value));
}

// Written so that NaN fails every range.
void require_number(double value, double lo, double hi, bool lo_open, const std::string& prefix,
                    const std::string& key, const std::string& range_text = "") {
  const bool above = lo_open ? value > lo : value >= lo;
  const std::string range = range_text.empty()
                                ? (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + "]"
                                : range_text;
  require(above && value <= hi, prefix, key, "a number in " + range + ", got " + format_number(value));
}

// Knot spacings below a quarter frame would only cost memory: nothing samples finer.
void require_knot_length(double value, double frame_spacing, const std::string& prefix, const std::string& key) {
  const double lo = frame_spacing / 4.0;
  require_number(value, lo, 1e7, false, prefix, key,
                 "[frame_spacing / 4 = " + format_number(lo) + ", 1e7] metres");
}

// One traversal: frames at `arc_length` (and `lateral` metres beside the route), seen under
// `condition` through `embedding`.
SimulatedTraversal simulate_traversal(const sim::Route& route, const std::vector<double>& arc_length,
                                      const std::vector<double>& lateral, const sim::PlaceModel& place,
                                      const sim::ConditionModel& condition, const Eigen::MatrixXd& embedding,
                                      const SimulatorOptions& o, sim::Stream noise_stream,
                                      sim::Stream corruption_stream) {
  sim::Rng noise_rng = sim::make_stream(o.seed, noise_stream);
  sim::Rng corruption_rng = sim::make_stream(o.seed, corruption_stream);
  const Eigen::MatrixXd latents = sim::latent_frames(arc_length, place, condition, o, noise_rng, corruption_rng);
  SimulatedTraversal t;
  t.descriptors = sim::render_descriptors(latents, embedding, kSensorNoiseShare * o.noise, noise_rng);
  if (o.positions == "frames") {
    t.positions = Matrix<double>(static_cast<int64_t>(arc_length.size()), 1);
    for (size_t k = 0; k < arc_length.size(); ++k) t.positions(static_cast<int64_t>(k), 0) = arc_length[k] / o.frame_spacing;
  } else {
    t.positions = sim::frame_positions(route, arc_length, lateral);
  }
  t.seq_bounds = sim::split_sequences(static_cast<int64_t>(arc_length.size()), o.num_sequences);
  return t;
}

}  // namespace

void SimulatorOptions::check(const std::string& prefix) const {
  const std::string& p = prefix;
  require_integer(reference_frames, 10, 1000000, p, "reference_frames");
  require_integer(dim, 2, 16384, p, "dim");
  require_integer(latent_dim, 2, 1024, p, "latent_dim");  // cost: N * dim * latent_dim
  require_number(frame_spacing, 0.0, 1000.0, true, p, "frame_spacing");
  require_number(speed_jitter, 0.0, 0.9, false, p, "speed_jitter");
  if (query_speed_min != 0 || query_speed_max != 0) {
    require_number(query_speed_min, 0.0, 4.0, true, p, "query_speed_min",
                   "(0, 4] reference frames per query frame (or 0 with query_speed_max 0: off)");
    require_number(query_speed_max, query_speed_min, 4.0, false, p, "query_speed_max",
                   "[query_speed_min = " + format_number(query_speed_min) + ", 4] reference frames per query frame");
  }
  // The query covers at least half the route.
  const double max_offset = route_length() / 2.0;
  require_number(query_offset, 0.0, max_offset, false, p, "query_offset",
                 "[0, route length / 2 = " + format_number(max_offset) + "] metres");
  // Half a frame spacing beside the path keeps a reference frame within frame_spacing of
  // every query frame (at most half a spacing along the route, half beside it).
  require_number(lateral_offset, 0.0, 0.5, false, p, "lateral_offset", "[0, 0.5] frame spacings");
  require_knot_length(appearance_length, frame_spacing, p, "appearance_length");
  require_number(aliasing, 0.0, 0.5, false, p, "aliasing");
  require_number(alias_length, 0.0, 1e7, true, p, "alias_length");
  require_number(alias_similarity, 0.0, 1.0, false, p, "alias_similarity");
  const int64_t max_rank = std::min(dim, latent_dim) / 2;
  require_integer(condition_rank, 0, max_rank, p, "condition_rank",
                  "[0, min(dim, latent_dim) / 2 = " + std::to_string(max_rank) + "]");
  require_number(condition_strength, 0.0, 100.0, false, p, "condition_strength");
  require_number(city_condition_share, 0.0, 1.0, false, p, "city_condition_share");
  require_knot_length(condition_length, frame_spacing, p, "condition_length");
  require_number(appearance_change, 0.0, 100.0, false, p, "appearance_change");
  require_number(distortion, 0.0, 1.0, false, p, "distortion");
  require_number(gain_jitter, 0.0, 2.0, false, p, "gain_jitter");
  require_number(noise, 0.0, 100.0, false, p, "noise");
  require_number(corrupt_prob, 0.0, 1.0, false, p, "corrupt_prob");
  if (positions != "metres" && positions != "frames")
    throw UserError(config_key(p, "positions") + ": expected metres or frames, got '" + positions + "'");
  // At least 20 reference frames per sequence leaves room for windows in the (possibly
  // shorter, by up to half) query's sequences too.
  const int64_t max_sequences = reference_frames / 20;
  require_integer(num_sequences, 1, std::max<int64_t>(1, max_sequences), p, "num_sequences",
                  "[1, reference_frames / 20 = " + std::to_string(std::max<int64_t>(1, max_sequences)) + "]");
}

SimulatedRoute simulate_route(const SimulatorOptions& options) {
  options.check("data.synthetic");
  const SimulatorOptions& o = options;
  using sim::Stream;
  const int64_t latent = std::min(o.latent_dim, o.dim);

  sim::Rng route_rng = sim::make_stream(o.seed, Stream::kRoute);
  const sim::Route route(o.route_length(), route_rng);
  const std::vector<double> reference_s = sim::reference_arc_lengths(o.reference_frames, o.frame_spacing);
  sim::Rng motion_rng = sim::make_stream(o.seed, Stream::kQueryMotion);
  const sim::QueryMotion query =
      o.query_speed_max > 0
          ? sim::drive_query_at_speed(o.route_length(), o.frame_spacing, o.query_speed_min, o.query_speed_max,
                                      o.query_offset, o.lateral_offset * o.frame_spacing, motion_rng)
          : sim::drive_query(o.route_length(), o.frame_spacing, o.speed_jitter, o.query_offset,
                             o.lateral_offset * o.frame_spacing, motion_rng);

  sim::Rng place_rng = sim::make_stream(o.seed, Stream::kPlace);
  sim::Rng alias_rng = sim::make_stream(o.seed, Stream::kAliasing);
  const sim::PlaceModel place(o, latent, place_rng, alias_rng);

  const int64_t world_seed = o.world_seed != 0 ? o.world_seed : o.seed;
  sim::Rng basis_rng = sim::make_stream(world_seed, Stream::kConditionBasis);
  const Eigen::MatrixXd condition_basis = sim::random_orthonormal(latent, o.condition_rank, basis_rng);
  // In a world of its own every condition direction is the city's already.
  const bool own_world = world_seed == o.seed;
  const double city_share = own_world ? 0.0 : o.city_condition_share;
  const double shared_strength = o.condition_strength * std::sqrt(1.0 - city_share);
  sim::Rng reference_condition_rng = sim::make_stream(o.seed, Stream::kReferenceCondition);
  sim::Rng query_condition_rng = sim::make_stream(o.seed, Stream::kQueryCondition);
  sim::ConditionModel reference_condition(condition_basis, shared_strength, o, reference_condition_rng);
  sim::ConditionModel query_condition(condition_basis, shared_strength, o, query_condition_rng);
  if (city_share > 0.0) {
    sim::Rng city_basis_rng = sim::make_stream(o.seed, Stream::kCityConditionBasis);
    const Eigen::MatrixXd city_basis = sim::random_orthonormal(latent, o.condition_rank, city_basis_rng);
    const double city_strength = o.condition_strength * std::sqrt(city_share);
    sim::Rng reference_city_rng = sim::make_stream(o.seed, Stream::kReferenceCityCondition);
    sim::Rng query_city_rng = sim::make_stream(o.seed, Stream::kQueryCityCondition);
    reference_condition.add_city_part(city_basis, city_strength, o, reference_city_rng);
    query_condition.add_city_part(city_basis, city_strength, o, query_city_rng);
  }

  sim::Rng embedding_rng = sim::make_stream(world_seed, Stream::kEmbedding);
  const Eigen::MatrixXd embedding = sim::random_orthonormal(o.dim, latent, embedding_rng);
  sim::Rng distortion_rng = sim::make_stream(o.seed, Stream::kQueryDistortion);
  const Eigen::MatrixXd query_embedding = sim::distorted_embedding(embedding, o, distortion_rng);

  SimulatedRoute out;
  out.reference = simulate_traversal(route, reference_s, {}, place, reference_condition, embedding, o,
                                     Stream::kReferenceNoise, Stream::kReferenceCorruption);
  out.query = simulate_traversal(route, query.arc_length, query.lateral, place, query_condition, query_embedding, o,
                                 Stream::kQueryNoise, Stream::kQueryCorruption);
  return out;
}

}  // namespace seqmatchnet
