#pragma once
// The embedded default data source: a simulated route driven twice.
//
// Users without descriptors of their own run everything on this. It produces what a NetVLAD
// pipeline would: a reference and a query traversal of one route, each frame with an
// L2-normalised float descriptor, a 2-D position in metres (UTM-like) and a sequence bound.
// It is built so that the effects the paper measures show up:
//
//  * Ground truth is positions only. The query drives the same route with its own speed
//    profile, a start offset and a small lateral offset, so query frame k is not reference
//    frame k; every query frame has a reference frame within frame_spacing.
//  * Place appearance varies smoothly along the route (knots every appearance_length metres),
//    so neighbouring frames look alike and distant ones do not.
//  * Perceptual aliasing: short stretches, far apart, look like copies of each other.
//    Single-frame matching confuses them; sequences, longer than the copies, much less.
//  * Per-frame noise and occasional corrupted frames (a passing truck, glare): what sequence
//    matching averages away.
//  * A condition change between traversals (illumination, season): a large nuisance component
//    in a low-rank subspace, different per traversal and varying along the route, plus a linear
//    distortion and per-dimension gains on the query. A learnt linear map shared by both
//    traversals can remove much of the former and some of the latter.
//
// How a descriptor is made: everything happens in a latent space of latent_dim dimensions
// (place + condition + per-traversal change + noise, with corruption), which a random
// orthonormal embedding maps to dim dimensions, where sensor noise is added and each row
// L2-normalised. Keeping the structure low-rank makes the difficulty nearly independent of
// dim (with i.i.d. noise in all of 4096 dimensions, distances would concentrate and matching
// become trivially easy). simulator_appearance.h has the formulas.
//
// Calibration with the defaults (Recall@1, true match within 2 * frame_spacing, windows of L
// frames, mean order-aligned distance): raw single frames ~0.33, raw L = 5 ~0.58, L = 5 after
// projecting out the top condition_rank principal directions of both traversals ~0.89.
// tests/data/simulator/simulator_test.cc measures this.
//
// Output is a deterministic function of the options (and the machine's libm); each random
// component has its own stream, so changing one knob leaves the others' draws unchanged.
// Cost is O(N * dim * latent_dim): 15000 frames at dim 4096 take 2-3 s on two cores, half of
// it allocating the 250 MB of output.

#include <cstddef>  // size_t, used by common/matrix.h
#include <cstdint>
#include <string>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/config/fields.h"

namespace seqmatchnet {

// YAML section data.synthetic. Lengths are in metres; "relative" magnitudes are relative to
// the norm of the place appearance (1 in latent space).
struct SimulatorOptions {
  int64_t seed = 1;                 // seeds every random stream; same seed, same route
  int64_t reference_frames = 3000;  // frames of the reference traversal (the route is as long)
  int64_t dim = 128;                // descriptor dimension D
  int64_t latent_dim = 64;          // dimension of the latent appearance space (capped at dim)
  double frame_spacing = 2.0;       // metres between consecutive reference frames
  double speed_jitter = 0.25;       // query frames per metre vary smoothly within (1 +- this) of the mean
  // A query faster or slower than the reference: when query_speed_max > 0, the query advances
  // v reference frame spacings per frame, v varying smoothly along the route (over tens of
  // metres) within [query_speed_min, query_speed_max], e.g. 0.7 and 1.4; its frame count then
  // follows from the drive and speed_jitter is not used. 0 and 0 (default) = off: the query has
  // as many frames per metre as the reference on average, within speed_jitter (today's drive).
  double query_speed_min = 0;
  double query_speed_max = 0;
  double query_offset = 7.0;        // query starts this far along the route, in metres
  double lateral_offset = 0.25;     // query drives up to this many frame spacings beside the path
  double appearance_length = 10.0;  // metres between appearance knots: how fast places change
  double aliasing = 0.25;           // share of the route covered by look-alike copies
  double alias_length = 12.0;       // mean length of one look-alike stretch, in metres
  double alias_similarity = 0.95;   // 1 = exact copy, 0 = unrelated: how alike copies look
  int64_t condition_rank = 4;       // rank of the condition (illumination/season) subspace
  double condition_strength = 0.7;  // relative norm of the condition component
  double condition_length = 30.0;   // metres between condition knots: how fast conditions drift
  double appearance_change = 0.6;   // relative norm of a per-traversal change no linear map undoes
  double distortion = 0.3;          // relative size of the query's random linear distortion
  double gain_jitter = 0.2;         // log-normal spread of the query's per-dimension gains
  double noise = 0.8;               // relative norm of per-frame noise
  double corrupt_prob = 0.05;       // chance that a frame is mostly replaced by a random vector
  int64_t num_sequences = 1;        // split each traversal into this many disjoint sequences
  // Seeds the descriptor space (the embedding of the latent space and the condition subspace);
  // 0 = `seed`. Routes ("cities") simulated with one world_seed and different seeds share what
  // a camera and NetVLAD share across cities, so a transform learnt on one applies to another.
  int64_t world_seed = 0;
  // Share (of its energy) of the condition component that lies in a subspace of this city's own
  // (condition_rank directions drawn from `seed`), the rest in the world's shared subspace: a
  // transform learnt on another city of the same world removes only the shared part, as
  // night-time in Brisbane is not night-time in Oxford. Used only when world_seed names a world
  // other than `seed` (otherwise every direction is the city's own already, and the data are
  // as without it). 0 = cross-city transfer of the condition is free.
  double city_condition_share = 0.5;
  std::string positions = "metres";  // metres: 2-D UTM-like; frames: 1-D distance along the route in frame spacings (Nordland-like)

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("seed", seed);
    v("reference_frames", reference_frames);
    v("dim", dim);
    v("latent_dim", latent_dim);
    v("frame_spacing", frame_spacing);
    v("speed_jitter", speed_jitter);
    v("query_speed_min", query_speed_min);
    v("query_speed_max", query_speed_max);
    v("query_offset", query_offset);
    v("lateral_offset", lateral_offset);
    v("appearance_length", appearance_length);
    v("aliasing", aliasing);
    v("alias_length", alias_length);
    v("alias_similarity", alias_similarity);
    v("condition_rank", condition_rank);
    v("condition_strength", condition_strength);
    v("condition_length", condition_length);
    v("appearance_change", appearance_change);
    v("distortion", distortion);
    v("gain_jitter", gain_jitter);
    v("noise", noise);
    v("corrupt_prob", corrupt_prob);
    v("num_sequences", num_sequences);
    v("world_seed", world_seed);
    v("city_condition_share", city_condition_share);
    v("positions", positions);
  }

  // Throws UserError("<prefix>.<key>: expected ..., got ...") for the first out-of-range value.
  void check(const std::string& prefix) const;

  // Metres from the first to the last reference frame.
  double route_length() const { return static_cast<double>(reference_frames - 1) * frame_spacing; }
};

struct SimulatedTraversal {
  Matrix<float> descriptors;   // [N, D] float32, every row L2-normalised
  Matrix<double> positions;    // [N, 2] metres (easting, northing), or [N, 1] frames along the route
  Matrix<int64_t> seq_bounds;  // [N, 2] [start, end) of the sequence holding each frame
};

struct SimulatedRoute {
  SimulatedTraversal reference;  // reference_frames frames, frame_spacing apart along the route
  SimulatedTraversal query;      // floor((route_length - query_offset) / frame_spacing) + 1 frames
};

// Simulates both traversals. Calls options.check("data.synthetic") first.
SimulatedRoute simulate_route(const SimulatorOptions& options);

}  // namespace seqmatchnet
