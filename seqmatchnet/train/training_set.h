#pragma once
// Which query frames train, and with which positives and potential negatives (release rules).

#include <random>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/data/traversal.h"

namespace seqmatchnet {

struct TrainingSet {
  const Traversal* reference = nullptr;
  const Traversal* query = nullptr;
  int64_t seq_len = 1;
  double negative_radius = 0;
  torch::Tensor reference_starts;  // [N] int64 centred-window starts, -1 where the window does not fit
  torch::Tensor query_starts;      // [M] int64, likewise
  std::vector<int64_t> queries;    // query frames used for training (window fits, >= 1 positive)
  std::vector<std::vector<int64_t>> positives;  // per entry of `queries`: reference frames within the
                                                // positive radius whose window fits
  std::vector<int64_t> candidate_references;    // reference frames whose window fits
};

// Builds the set: drops query frames whose centred window crosses a bound and those without a
// non-trivial positive (within positive_radius). The traversals must outlive the result.
TrainingSet make_training_set(const Traversal& reference, const Traversal& query, int64_t seq_len,
                              double positive_radius, double negative_radius);

// Draws up to `count` distinct potential negatives of query frame q, uniformly among the
// fitting reference frames (rejection sampling; gives up after 20 * count draws).
std::vector<int64_t> sample_potential_negatives(const TrainingSet& set, int64_t q, int64_t count, std::mt19937_64& rng);

}  // namespace seqmatchnet
