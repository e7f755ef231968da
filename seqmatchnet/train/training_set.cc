#include "seqmatchnet/train/training_set.h"

#include <algorithm>
#include <unordered_set>

#include "seqmatchnet/data/windows.h"

namespace seqmatchnet {

namespace {

torch::Tensor fitting_starts(const Traversal& t, int64_t seq_len) {
  const torch::Tensor fits = centred_window_fits(t.seq_bounds, seq_len);
  return (torch::arange(t.size(), torch::kInt64) - seq_len / 2).masked_fill(~fits, -1);
}

}  // namespace

TrainingSet make_training_set(const Traversal& reference, const Traversal& query, int64_t seq_len,
                              double positive_radius, double negative_radius) {
  TrainingSet set;
  set.reference = &reference;
  set.query = &query;
  set.seq_len = seq_len;
  set.negative_radius = negative_radius;
  set.reference_starts = fitting_starts(reference, seq_len);
  set.query_starts = fitting_starts(query, seq_len);
  const torch::Tensor ref_fits = set.reference_starts >= 0;
  const auto ref_fit = ref_fits.accessor<bool, 1>();
  for (int64_t r = 0; r < reference.size(); ++r) {
    if (ref_fit[r]) set.candidate_references.push_back(r);
  }
  const auto q_start = set.query_starts.accessor<int64_t, 1>();
  const int64_t block = std::max<int64_t>(1, (int64_t{1} << 24) / std::max<int64_t>(reference.size(), 1));
  for (int64_t j0 = 0; j0 < query.size(); j0 += block) {
    const int64_t j1 = std::min(query.size(), j0 + block);
    const torch::Tensor within =
        (torch::cdist(query.positions.slice(0, j0, j1), reference.positions) <= positive_radius) & ref_fits.unsqueeze(0);
    for (int64_t j = j0; j < j1; ++j) {
      if (q_start[j] < 0) continue;
      const torch::Tensor refs = within[j - j0].nonzero().flatten();
      if (refs.numel() == 0) continue;
      set.queries.push_back(j);
      set.positives.emplace_back(refs.data_ptr<int64_t>(), refs.data_ptr<int64_t>() + refs.numel());
    }
  }
  return set;
}

std::vector<int64_t> sample_potential_negatives(const TrainingSet& set, int64_t q, int64_t count, std::mt19937_64& rng) {
  std::vector<int64_t> out;
  if (set.candidate_references.empty()) return out;
  std::uniform_int_distribution<size_t> pick(0, set.candidate_references.size() - 1);
  std::unordered_set<int64_t> seen;
  const double* ref_pos = set.reference->positions.data_ptr<double>();
  const int64_t dims = set.reference->positions.size(1);
  const auto q_acc = set.query->positions.accessor<double, 2>();
  for (int64_t tries = 0; tries < 20 * count && static_cast<int64_t>(out.size()) < count; ++tries) {
    const int64_t r = set.candidate_references[pick(rng)];
    double sq = 0;
    for (int64_t d = 0; d < dims; ++d) {
      const double diff = ref_pos[r * dims + d] - q_acc[q][d];
      sq += diff * diff;
    }
    if (sq > set.negative_radius * set.negative_radius && seen.insert(r).second) out.push_back(r);
  }
  return out;
}

}  // namespace seqmatchnet
