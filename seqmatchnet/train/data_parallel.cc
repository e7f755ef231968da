#include "seqmatchnet/train/data_parallel.h"

#include <algorithm>
#include <map>
#include <numeric>

#include "seqmatchnet/common/splitmix.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/train/triplet_tensor.h"

namespace seqmatchnet {

namespace {

uint64_t key(uint64_t seed, int64_t epoch, int64_t query) {
  return splitmix64(splitmix64(splitmix64(seed) ^ static_cast<uint64_t>(epoch)) ^ static_cast<uint64_t>(query));
}

int64_t pair_count(std::vector<Triplet>::const_iterator begin, std::vector<Triplet>::const_iterator end) {
  int64_t n = 0;
  for (auto it = begin; it != end; ++it) n += static_cast<int64_t>(it->negatives.size());
  return n;
}

// Every rank's new negatives into this rank's cache (its own are there already).
void merge_negatives(NegativeMiner& miner, const std::vector<Triplet>& triplets) {
  std::map<int64_t, std::vector<int64_t>> cache(miner.negative_cache().begin(), miner.negative_cache().end());
  for (const Triplet& t : triplets) cache[t.query] = t.negatives;
  std::vector<int64_t> flat;
  for (const auto& [q, negatives] : cache) {
    if (negatives.empty()) continue;
    flat.push_back(q);
    flat.push_back(static_cast<int64_t>(negatives.size()));
    flat.insert(flat.end(), negatives.begin(), negatives.end());
  }
  miner.import_cache(torch::tensor(flat, torch::kInt64));
}

}  // namespace

std::vector<int64_t> epoch_order(size_t n, uint64_t seed, int64_t epoch) {
  std::vector<int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(key(seed, epoch, -1));
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

std::mt19937_64 query_rng(uint64_t seed, int64_t epoch, int64_t query) { return std::mt19937_64(key(seed, epoch, query)); }

DataParallel::DataParallel(Communicator* comm, uint64_t seed) : comm_(comm), seed_(seed) {}

int64_t DataParallel::rank() const { return comm_ ? comm_->rank() : 0; }
int64_t DataParallel::size() const { return comm_ ? comm_->size() : 1; }

void DataParallel::synchronise(const std::vector<torch::Tensor>& parameters) {
  if (size() == 1) return;
  const torch::NoGradGuard no_grad;
  for (torch::Tensor p : parameters) {
    torch::Tensor host = p.detach().to(torch::kCPU).contiguous();
    comm_->broadcast_from_rank0(host);
    p.copy_(host.to(p.device()));
  }
}

std::vector<Triplet> DataParallel::mine_chunk(NegativeMiner& miner, const TrainingSet& set, FrameEncoder model,
                                              const std::vector<int64_t>& chunk, int64_t epoch,
                                              const torch::Device& device, MiningStats* stats) {
  const torch::NoGradGuard no_grad;
  // This rank's rows of the reference embedding, then all of them.
  const torch::Tensor& frames = frames_of(*set.reference, model);
  const Shard rows = shard_of(static_cast<size_t>(frames.size(0)), rank(), size());
  torch::Tensor reference = embed_frames(
      model, frames.narrow(0, static_cast<int64_t>(rows.begin), static_cast<int64_t>(rows.size())), device);
  if (size() > 1) reference = comm_->all_gather_rows(reference.to(torch::kCPU)).to(device);

  const Shard mine = shard_of(chunk.size(), rank(), size());
  const std::vector<int64_t> local(chunk.begin() + static_cast<std::ptrdiff_t>(mine.begin),
                                   chunk.begin() + static_cast<std::ptrdiff_t>(mine.end));
  std::vector<Triplet> triplets;
  if (!local.empty()) {
    const torch::Tensor query = embed_query_windows(model, set, local, device);
    triplets = mine_all(miner, set, local, miner.mining_distances(local, reference, query), epoch, nullptr);
  }
  if (size() > 1) {
    triplets = unflatten_triplets(comm_->all_gather_rows(flatten_triplets(triplets)));
    merge_negatives(miner, triplets);
  }
  if (stats) {
    stats->mined += static_cast<int64_t>(triplets.size());
    stats->skipped += static_cast<int64_t>(chunk.size() - triplets.size());
  }
  return triplets;
}

std::vector<Triplet> DataParallel::mine_all(NegativeMiner& miner, const TrainingSet& set,
                                            const std::vector<int64_t>& chunk, const torch::Tensor& distances,
                                            int64_t epoch, MiningStats* stats) const {
  const torch::Tensor on_cpu = distances.to(torch::kCPU);
  std::vector<Triplet> triplets;
  for (size_t k = 0; k < chunk.size(); ++k) {
    std::mt19937_64 rng = query_rng(seed_, epoch, set.queries[static_cast<size_t>(chunk[k])]);
    std::vector<Triplet> one = miner.mine({chunk[k]}, on_cpu.narrow(1, static_cast<int64_t>(k), 1), rng, nullptr);
    for (Triplet& t : one) triplets.push_back(std::move(t));
  }
  if (stats) {
    stats->mined += static_cast<int64_t>(triplets.size());
    stats->skipped += static_cast<int64_t>(chunk.size() - triplets.size());
  }
  return triplets;
}

StepResult DataParallel::step(const std::vector<torch::Tensor>& parameters, torch::optim::Optimizer& optimizer,
                              const std::vector<Triplet>& batch, const BatchLoss& loss_of, bool stop_here) {
  const Shard slice = shard_of(batch.size(), rank(), size());
  const auto begin = batch.begin() + static_cast<std::ptrdiff_t>(slice.begin);
  const auto end = batch.begin() + static_cast<std::ptrdiff_t>(slice.end);
  const int64_t pairs = pair_count(batch.begin(), batch.end()), local_pairs = pair_count(begin, end);
  optimizer.zero_grad();
  double loss_value = 0;
  if (slice.size() > 0) {
    torch::Tensor loss = loss_of(std::vector<Triplet>(begin, end));
    if (local_pairs != pairs) loss = loss * (static_cast<double>(local_pairs) / static_cast<double>(pairs));
    loss.backward();
    loss_value = loss.item<double>();
  }
  StepResult result{loss_value, stop_here};
  if (size() > 1) {
    // One all-reduce: every gradient, then the loss and the stop flag.
    std::vector<torch::Tensor> params = parameters;
    std::vector<torch::Tensor> parts;
    for (const torch::Tensor& p : params) {
      parts.push_back(p.grad().defined() ? p.grad().detach().to(torch::kCPU, torch::kFloat32).flatten()
                                         : torch::zeros({p.numel()}, torch::kFloat32));
    }
    parts.push_back(torch::tensor({static_cast<float>(loss_value), stop_here ? 1.0f : 0.0f}, torch::kFloat32));
    torch::Tensor flat = torch::cat(parts);
    comm_->all_reduce_sum(flat);
    int64_t offset = 0;
    for (torch::Tensor& p : params) {
      const torch::Tensor reduced = flat.narrow(0, offset, p.numel()).view(p.sizes()).to(p.device(), p.scalar_type());
      if (p.grad().defined()) {
        p.mutable_grad().copy_(reduced);
      } else {
        p.mutable_grad() = reduced.clone();
      }
      offset += p.numel();
    }
    result.loss = static_cast<double>(flat[offset].item<float>());
    result.stop = flat[offset + 1].item<float>() > 0.5f;
  }
  optimizer.step();
  return result;
}

}  // namespace seqmatchnet
