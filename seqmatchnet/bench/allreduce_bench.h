#pragma once
// `seqmatchnet bench --allreduce`: the time one all-reduce (sum) of a rows x cols float32
// tensor takes through the job's process group: the gradient exchange of one training step for
// a D x D transform (D = 4096: 64 MiB), which sets the communication / computation ratio.

#include <cstdint>
#include <string>

#include "seqmatchnet/distributed/communicator.h"

namespace seqmatchnet {

struct AllReduceTiming {
  int64_t ranks = 1;
  int64_t bytes = 0;
  double best_seconds = 0;    // best of the repeats
  double median_seconds = 0;
  // Bus bandwidth as NCCL's tests define it: bytes x 2 (ranks - 1) / ranks / time, what each
  // link carries in a ring all-reduce; comparable across rank counts.
  double bus_gbytes_per_second() const;
  std::string format() const;
};

// Every rank calls it with the same arguments; each repeat starts together (a small all-reduce
// first) and the slowest rank's time counts (max over ranks).
AllReduceTiming time_all_reduce(Communicator& comm, int64_t rows, int64_t cols, int64_t repeats);

}  // namespace seqmatchnet
