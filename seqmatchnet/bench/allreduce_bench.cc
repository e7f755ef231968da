#include "seqmatchnet/bench/allreduce_bench.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include <fmt/format.h>

namespace seqmatchnet {

double AllReduceTiming::bus_gbytes_per_second() const {
  if (ranks < 2 || best_seconds <= 0) return 0;
  return static_cast<double>(bytes) * 2.0 * static_cast<double>(ranks - 1) / static_cast<double>(ranks) /
         best_seconds / 1e9;
}

std::string AllReduceTiming::format() const {
  return fmt::format("all_reduce of {:.1f} MiB over {} ranks (Gloo): best {:.1f} ms, median {:.1f} ms, bus {:.2f} GB/s\n",
                     static_cast<double>(bytes) / (1 << 20), ranks, best_seconds * 1e3, median_seconds * 1e3,
                     bus_gbytes_per_second());
}

AllReduceTiming time_all_reduce(Communicator& comm, int64_t rows, int64_t cols, int64_t repeats) {
  torch::Tensor data = torch::rand({rows, cols}, torch::kFloat32);
  torch::Tensor sync = torch::zeros({1}, torch::kFloat32);
  comm.all_reduce_sum(data);  // warm-up: Gloo's buffers and the pairs' first transfers
  std::vector<double> times;
  for (int64_t i = 0; i < repeats; ++i) {
    comm.all_reduce_sum(sync);
    const auto start = std::chrono::steady_clock::now();
    comm.all_reduce_sum(data);
    torch::Tensor elapsed = torch::tensor({std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
                                          torch::kFloat64);
    // The slowest rank's time counts.
    const torch::Tensor all = comm.all_gather_rows(elapsed);
    times.push_back(all.max().item<double>());
  }
  std::sort(times.begin(), times.end());
  AllReduceTiming t;
  t.ranks = comm.size();
  t.bytes = rows * cols * static_cast<int64_t>(sizeof(float));
  t.best_seconds = times.front();
  t.median_seconds = times[times.size() / 2];
  return t;
}

}  // namespace seqmatchnet
