#pragma once
// Wall-clock seconds since a start point, for the timings runs report.

#include <chrono>

namespace seqmatchnet {

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace seqmatchnet
