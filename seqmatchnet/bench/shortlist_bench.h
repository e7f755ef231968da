#pragma once
// `seqmatchnet bench --shortlist`: the shortlist (match/shortlist.h) at map sizes where the
// exhaustive N x M matrix stops fitting.
//
// On a simulated route of n_ref reference frames (D = dim) it matches the first n_query query
// frames, timing index construction, FAISS search and sequence re-ranking, and reports memory
// three ways: the bytes of the shortlist's own structures (index, largest search chunk, [M, K]
// output), the process's peak resident memory before and after (VmHWM, reset first where the
// kernel allows, after returning freed heap pages to the kernel), and the reference lines (N + M) K * 12 bytes and N M * 4 bytes (the matrix the
// exhaustive path would hold). When that matrix is at most exhaustive_limit_mib, the exhaustive
// path runs too (after the peak is read) and both Recall@1 values are shown.

#include <string>

#include "seqmatchnet/bench/benchmarks.h"
#include "seqmatchnet/match/shortlist.h"

namespace seqmatchnet {

struct ShortlistBenchReport {
  int64_t n_ref = 0, n_query = 0, dim = 0, seq_len = 0;
  ShortlistOptions shortlist;
  int threads = 0;
  double simulate_seconds = 0;
  ShortlistStats stats;
  double total_seconds = 0;          // build + search + re-rank, end to end
  double peak_before_mib = 0;        // VmHWM once the data is in memory (after the reset)
  double peak_after_mib = 0;         // VmHWM after the shortlist
  bool peak_was_reset = false;       // whether /proc/self/clear_refs reset VmHWM to VmRSS
  double recall_at_1 = 0;            // shortlist, radius 2 * frame_spacing
  double exhaustive_recall_at_1 = -1;  // -1: the exhaustive path was skipped (matrix too large)
  double exhaustive_seconds = 0;

  std::string format() const;
};

ShortlistBenchReport run_shortlist_benchmark(const BenchOptions& options);

}  // namespace seqmatchnet
