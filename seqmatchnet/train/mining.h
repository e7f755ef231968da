#pragma once
// Online hard-negative mining, as the authors' release does it, with the mining metric either
// single-frame or sequence matching (paper Sec. 3.2).
//
// At each cache refresh, for the next chunk of queries: every training frame is passed through
// the current model, the mining-metric distances between all reference windows and the chunk's
// query windows are computed, and per query
//   - the positive is the non-trivial positive nearest under the mining metric (d_pos);
//   - candidates are `negative_pool` random potential negatives plus the query's negatives of
//     the previous round (its cache);
//   - among the `hard_candidates` nearest candidates, those violating the margin
//     (d_neg < d_pos + sqrt(margin)) are kept, at most `negatives`, nearest first;
//   - a query with no violating negative is skipped for this round.

#include <random>
#include <unordered_map>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/train_options.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {

struct Triplet {
  int64_t query = 0;                // query frame (centre of its window)
  int64_t positive = 0;             // reference frame
  std::vector<int64_t> negatives;   // reference frames, hardest first (1..negatives of them)
};

struct MiningStats {
  int64_t mined = 0;    // queries that got a triplet
  int64_t skipped = 0;  // queries without a margin-violating negative
};

// The query traversal as mining reads it: only the frames the windows of `entries` (indices
// into set.queries) use are transformed by `model`, the rest stay zero ([M, D']).
torch::Tensor embed_query_windows(FrameEncoder model, const TrainingSet& set, const std::vector<int64_t>& entries,
                                  const torch::Device& device);

class NegativeMiner {
 public:
  // `aggregation`: how sequence mining sums Eq. 4 (match.aggregation; same numbers either way).
  NegativeMiner(const TrainingSet& set, const TrainOptions& options,
                Aggregation aggregation = Aggregation::kShiftedDiagonal);

  // Mines triplets for the query entries `chunk` (indices into set.queries), given the mining
  // distances `distances` [N_ref, chunk.size()] (float, CPU or device; column k belongs to
  // chunk[k]). Updates each query's negative cache.
  std::vector<Triplet> mine(const std::vector<int64_t>& chunk, const torch::Tensor& distances, std::mt19937_64& rng,
                            MiningStats* stats);

  // Computes the mining distances for `chunk` from embedded frames: reference [N_ref, D'],
  // query [M, D'] (L2-normalised, the whole split). Sequence mining uses Eq. 4 restricted to
  // the chunk's columns; single-frame mining the centre frames only.
  torch::Tensor mining_distances(const std::vector<int64_t>& chunk, const torch::Tensor& reference,
                                 const torch::Tensor& query) const;

  // One cache refresh: every reference frame through `model` (or only L2-normalised when it is
  // empty), and of the query traversal only the frames the chunk's windows use, since mining
  // reads no other (the release transforms every query frame at every refresh); then
  // mining_distances. Same numbers as embedding everything.
  torch::Tensor refresh(FrameEncoder model, const std::vector<int64_t>& chunk, const torch::Device& device) const;

  // Per query frame: its negatives of the previous round (for checkpoints and tests).
  const std::unordered_map<int64_t, std::vector<int64_t>>& negative_cache() const { return cache_; }

  // The cache as one flat int64 tensor [q, count, n_1 .. n_count, q, ...] (sorted by q), and
  // back, so that a resumed run mines exactly as an uninterrupted one.
  torch::Tensor export_cache() const;
  void import_cache(const torch::Tensor& flat);

 private:
  const TrainingSet& set_;
  TrainOptions options_;
  Aggregation aggregation_;
  std::unordered_map<int64_t, std::vector<int64_t>> cache_;
};

}  // namespace seqmatchnet
