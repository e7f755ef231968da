#pragma once
// How the work of one training step is shared among the workers of a data-parallel job so
// that N workers take exactly the steps one process takes (up to float summation order):
//   - the epoch's query order is a permutation keyed by (seed, epoch), the same on every rank;
//   - at each cache refresh the chunk's queries are split into contiguous shards, one per rank;
//     rank r embeds its share of the reference frames (all-gathered into the whole embedding)
//     and its shard's query windows, computes its shard's mining distances, and mines each of
//     its queries with an RNG keyed by (seed, epoch, query), so a query's negatives do not
//     depend on which rank mines it or how many there are. The triplets are all-gathered in
//     rank order, which is the chunk's order, and every rank's negative cache takes the new
//     negatives of all ranks;
//   - each global batch of train.batch_size triplets is split into contiguous slices; rank r's
//     loss is its pairs' share of the batch mean (its mean x its pairs / the batch's pairs), and
//     one all-reduce sums every gradient (with the loss and the stop flag) over the ranks, so
//     that every rank's optimiser takes the one process's step from the same gradient.
// Without a communicator (or in a world of one) the same code runs with a single shard.
// Sequence-descriptor models (model.kind seqnet) share the step the same way; their mining
// distances are not sharded: every rank computes the chunk's and mines all of it with the same
// keyed RNGs (mine_all), which gives the same triplets on every rank without a gather.

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/distributed/shard.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {

// A permutation of 0..n-1 keyed by (seed, epoch).
std::vector<int64_t> epoch_order(size_t n, uint64_t seed, int64_t epoch);

// The RNG that mines query frame `query` in epoch `epoch`.
std::mt19937_64 query_rng(uint64_t seed, int64_t epoch, int64_t query);

struct StepResult {
  double loss = 0;     // the global batch's mean triplet loss
  bool stop = false;   // some rank had a stop request (all ranks then stop after this step)
};

class DataParallel {
 public:
  // `comm` may be null (one process). It must outlive this object.
  DataParallel(Communicator* comm, uint64_t seed);

  int64_t rank() const;
  int64_t size() const;

  // Rank 0's parameters into every rank's model (they start equal from the seed; this makes it so).
  void synchronise(const std::vector<torch::Tensor>& parameters);

  // One cache refresh and mining of `chunk` (indices into set.queries) as the header says;
  // returns the chunk's triplets (the same on every rank) and counts mined / skipped over all
  // ranks into *stats.
  std::vector<Triplet> mine_chunk(NegativeMiner& miner, const TrainingSet& set, FrameEncoder model,
                                  const std::vector<int64_t>& chunk, int64_t epoch, const torch::Device& device,
                                  MiningStats* stats);

  // Mines every query of `chunk` from its mining distances `distances` ([reference windows,
  // chunk.size()], the same on every rank), each with the RNG keyed by (seed, epoch, query).
  std::vector<Triplet> mine_all(NegativeMiner& miner, const TrainingSet& set, const std::vector<int64_t>& chunk,
                                const torch::Tensor& distances, int64_t epoch, MiningStats* stats) const;

  // The loss of some triplets under the model being trained (a scalar with a graph to `parameters`).
  using BatchLoss = std::function<torch::Tensor(const std::vector<Triplet>& triplets)>;

  // One optimiser step on the global batch `batch`, whose loss is `loss_of` over the model's
  // `parameters`; `stop_here`: this rank has a stop request.
  StepResult step(const std::vector<torch::Tensor>& parameters, torch::optim::Optimizer& optimizer,
                  const std::vector<Triplet>& batch, const BatchLoss& loss_of, bool stop_here);

 private:
  Communicator* comm_;
  uint64_t seed_;
};

}  // namespace seqmatchnet
