#pragma once
// The contiguous share of n items one rank of a job takes: training's queries and batches
// (train/data_parallel.h), an evaluation's query frames (eval/shared_retrieval.h).

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace seqmatchnet {

// The share [begin, end) of `n` items that rank `rank` of `size` takes: the first n % size
// ranks take one more.
struct Shard {
  size_t begin = 0, end = 0;
  size_t size() const { return end - begin; }
};

inline Shard shard_of(size_t n, int64_t rank, int64_t size) {
  const size_t r = static_cast<size_t>(rank), s = static_cast<size_t>(size);
  const size_t base = n / s, extra = n % s;
  const size_t begin = r * base + std::min(r, extra);
  return {begin, begin + base + (r < extra ? 1 : 0)};
}

}  // namespace seqmatchnet
