#pragma once
// The collectives data-parallel training needs, over LibTorch's c10d: a Gloo process group (CPU
// tensors) whose rendezvous is a TCPStore at MASTER_ADDR:MASTER_PORT or a FileStore
// (world.h). A world of one needs no c10d at all: every collective is then the identity.
//
// Failures are one line, naming this rank and, when it can be told, the lost one:
//   - a rendezvous that is not complete within `rendezvous_timeout` (a master that cannot be
//     reached, a worker that never came): "rank 1: rendezvous at 10.0.0.1:29500 not complete
//     after 60 s (...)";
//   - a collective that fails because a peer died (its sockets close at once, so this is seen
//     within a second) or did not answer within `collective_timeout`: "rank 0: lost rank 1
//     (pid 4242 on node7, no longer running) during all_reduce: <gloo's reason>".
// Both throw DistributedError; the command line prints the line and exits 1.

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/distributed/world.h"

namespace seqmatchnet {

class DistributedError : public std::runtime_error {
 public:
  explicit DistributedError(const std::string& message) : std::runtime_error(message) {}
};

struct CommunicatorOptions {
  std::chrono::seconds rendezvous_timeout{300};  // every worker must have joined by then
  std::chrono::seconds collective_timeout{60};   // a collective waits this long for a silent peer
  int64_t gloo_threads = 1;                      // Gloo's own worker threads (the wire, not compute)
};

class Communicator {
 public:
  // Joins the job `world` describes (blocking until every worker has, or the timeout). A world
  // of one returns at once.
  Communicator(const World& world, const CommunicatorOptions& options);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  int64_t rank() const { return world_.rank; }
  int64_t size() const { return world_.size; }
  const World& world() const { return world_; }

  // In place: every rank's `t` (contiguous CPU, same shape and dtype everywhere) replaced by the
  // elementwise sum over ranks. All ranks receive the same bytes.
  void all_reduce_sum(torch::Tensor& t);

  // The ranks' `local` tensors (CPU, same dtype and trailing shape; their first dimensions may
  // differ) concatenated along dim 0 in rank order, on every rank.
  torch::Tensor all_gather_rows(const torch::Tensor& local);

  // Rank 0's `t` (same shape and dtype on every rank) copied into every rank's `t`.
  void broadcast_from_rank0(torch::Tensor& t);

  // For ranks other than 0 while rank 0 works alone (validation, checkpoints): waits, without a
  // deadline, until rank 0 publishes `key` with publish(), and returns its value. Checks every
  // second that rank 0 is still alive (its process when on this machine, the store otherwise)
  // and throws DistributedError naming it when it is not.
  std::string wait_for_rank0(const std::string& key);
  void publish(const std::string& key, const std::string& value);  // rank 0

  // Every rank: waits, without a deadline, until every rank has called it (the n-th call of each
  // rank meets the n-th of the others), with wait_for_rank0's check every second that the ranks
  // it waits for are alive; DistributedError naming `what` and the lost rank otherwise. Before a
  // collective that ends work whose shares may finish far apart (an evaluation's), so that the
  // collective's own timeout only covers the transfer.
  void wait_for_all(const std::string& what);

 private:
  [[noreturn]] void lost(const std::string& operation, const std::string& reason) const;
  // The value of store key `full` once rank `from` has set it (see wait_for_rank0).
  std::string wait_for_key(const std::string& full, int64_t from, const std::string& what);

  struct Group;
  World world_;
  CommunicatorOptions options_;
  std::unique_ptr<Group> group_;  // null in a world of one
  int64_t meetings_ = 0;          // wait_for_all calls so far: the key of the next
};

}  // namespace seqmatchnet
