#pragma once
// SplitMix64's finaliser: a bijection of 64-bit integers that spreads every input bit over the
// output. Chained over (seed, epoch, item) it keys the trainer's per-item random draws (mining's
// candidates, the epoch order, augmentation), so that a draw never depends on what came before.

#include <cstdint>

namespace seqmatchnet {

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace seqmatchnet
