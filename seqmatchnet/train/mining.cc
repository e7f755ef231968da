#include "seqmatchnet/train/mining.h"

#include <algorithm>
#include <limits>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/sequence_distance.h"

namespace seqmatchnet {

NegativeMiner::NegativeMiner(const TrainingSet& set, const TrainOptions& options, Aggregation aggregation)
    : set_(set), options_(options), aggregation_(aggregation) {}

torch::Tensor NegativeMiner::mining_distances(const std::vector<int64_t>& chunk, const torch::Tensor& reference,
                                              const torch::Tensor& query) const {
  std::vector<int64_t> frames;
  frames.reserve(chunk.size());
  for (int64_t k : chunk) frames.push_back(set_.queries[static_cast<size_t>(k)]);
  const torch::Tensor centres = torch::tensor(frames, torch::kInt64);
  if (options_.mining == TripletMetric::kSeqMatch) {
    const torch::Tensor starts = set_.query_starts.index_select(0, centres);
    if (options_.velocities != std::vector<double>{1.0}) {
      return velocity_distance_columns(reference, query, set_.reference->seq_bounds, starts, set_.seq_len,
                                       options_.velocities, aggregation_);
    }
    return sequence_distance_columns(reference, query, set_.reference_starts, starts, set_.seq_len, aggregation_);
  }
  const torch::NoGradGuard no_grad;
  torch::Tensor d = frame_distance_matrix(reference, query.index_select(0, centres.to(query.device())));
  return d.masked_fill_(~(set_.reference_starts >= 0).to(d.device()).unsqueeze(1), std::numeric_limits<float>::infinity());
}

torch::Tensor embed_query_windows(FrameEncoder model, const TrainingSet& set, const std::vector<int64_t>& entries,
                                  const torch::Device& device) {
  std::vector<int64_t> centres;
  centres.reserve(entries.size());
  for (int64_t k : entries) centres.push_back(set.queries[static_cast<size_t>(k)]);
  const torch::Tensor starts = set.query_starts.index_select(0, torch::tensor(centres, torch::kInt64));
  const torch::Tensor used = std::get<0>(at::_unique(window_frames(starts, set.seq_len).flatten(), /*sorted=*/true));
  const torch::Tensor embedded = embed_frames(model, frames_of(*set.query, model).index_select(0, used), device);
  torch::Tensor query = torch::zeros({set.query->size(), embedded.size(1)}, embedded.options());
  query.index_copy_(0, used.to(device), embedded);
  return query;
}

torch::Tensor NegativeMiner::refresh(FrameEncoder model, const std::vector<int64_t>& chunk,
                                     const torch::Device& device) const {
  const torch::Tensor reference = embed_traversal_frames(model, *set_.reference, device);
  return mining_distances(chunk, reference, embed_query_windows(model, set_, chunk, device));
}

std::vector<Triplet> NegativeMiner::mine(const std::vector<int64_t>& chunk, const torch::Tensor& distances,
                                         std::mt19937_64& rng, MiningStats* stats) {
  const torch::Tensor d_cpu = distances.to(torch::kCPU, torch::kFloat32).contiguous();
  const auto d = d_cpu.accessor<float, 2>();
  const double margin = options_.hinge_margin();
  std::vector<Triplet> triplets;
  for (size_t k = 0; k < chunk.size(); ++k) {
    const size_t entry = static_cast<size_t>(chunk[k]);
    const int64_t q = set_.queries[entry];
    const auto& positives = set_.positives[entry];
    int64_t positive = positives.front();
    for (int64_t p : positives) {
      if (d[p][k] < d[positive][k]) positive = p;
    }
    const double d_pos = d[positive][k];

    std::vector<int64_t> candidates = sample_potential_negatives(set_, q, options_.negative_pool, rng);
    auto& cached = cache_[q];
    candidates.insert(candidates.end(), cached.begin(), cached.end());
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    std::stable_sort(candidates.begin(), candidates.end(), [&](int64_t a, int64_t b) { return d[a][k] < d[b][k]; });
    if (static_cast<int64_t>(candidates.size()) > options_.hard_candidates) candidates.resize(options_.hard_candidates);

    Triplet t{q, positive, {}};
    for (int64_t r : candidates) {
      if (static_cast<int64_t>(t.negatives.size()) >= options_.negatives) break;
      if (d[r][k] < d_pos + margin) t.negatives.push_back(r);
    }
    if (t.negatives.empty()) {
      if (stats) ++stats->skipped;
      continue;
    }
    cached = t.negatives;
    if (stats) ++stats->mined;
    triplets.push_back(std::move(t));
  }
  return triplets;
}

torch::Tensor NegativeMiner::export_cache() const {
  std::vector<int64_t> queries;
  for (const auto& entry : cache_) {
    if (!entry.second.empty()) queries.push_back(entry.first);
  }
  std::sort(queries.begin(), queries.end());
  std::vector<int64_t> flat;
  for (int64_t q : queries) {
    const auto& negatives = cache_.at(q);
    flat.push_back(q);
    flat.push_back(static_cast<int64_t>(negatives.size()));
    flat.insert(flat.end(), negatives.begin(), negatives.end());
  }
  return torch::tensor(flat, torch::kInt64);
}

void NegativeMiner::import_cache(const torch::Tensor& flat) {
  cache_.clear();
  const torch::Tensor c = flat.to(torch::kCPU, torch::kInt64).contiguous();
  const int64_t* v = c.data_ptr<int64_t>();
  for (int64_t i = 0; i + 1 < c.numel();) {
    const int64_t q = v[i], count = v[i + 1];
    cache_[q] = std::vector<int64_t>(v + i + 2, v + i + 2 + count);
    i += 2 + count;
  }
}

}  // namespace seqmatchnet
