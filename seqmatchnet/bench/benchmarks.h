#pragma once
// `seqmatchnet bench`: times the hot paths against what the machine allows.
//
// Each row gives the wall time (best of `repeats`), the achieved rate (GFLOP/s for matrix work,
// GB/s for memory-bound work) and the floor it is measured against: the flops at the machine's
// measured matrix-product rate, or the bytes read and written at its measured copy bandwidth.

#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/match/shortlist.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

struct BenchOptions {
  int64_t n_ref = 3000;         // reference frames
  int64_t n_query = 3000;       // query frames
  int64_t dim = 4096;           // descriptor dimension D
  int64_t seq_len = 5;          // L
  int64_t top_k = 10;           // K of the retrieval row
  int64_t epoch_frames = 3000;  // frames per traversal of the simulated route of the epoch row (0 = skip)
  int64_t repeats = 3;          // timed runs per row (the best is reported)
  int64_t online_map_frames = 100000;  // map size of the online-localisation rows (0 = skip)
  // Velocities of the velocity-tolerant aggregation row (match/velocity.h), timed against the
  // v = 1 shifted row: its budget is (slopes + 1) x that row.
  std::vector<double> velocities = {0.8, 1.0, 1.25, 1.5, 2.0};

  // --shortlist: time the shortlist at map scale instead (bench/shortlist_bench.h). Its index
  // and k come from `shortlist` (enabled is ignored); the exhaustive path runs beside it only
  // while its N x M matrix stays within exhaustive_limit_mib.
  bool run_shortlist = false;
  ShortlistOptions shortlist;
  int64_t exhaustive_limit_mib = 4096;

  // --product: time only one float32 matrix product [n_ref, dim] x [dim, n_query], the floor of
  // `match` on that many frames (scripts/bench-match.sh sets the whole `match` process beside it).
  bool run_product = false;

  // --precision: the products of the default rows (distances, mining, the training step and
  // epoch; runtime/precision.h), so that `bench --precision bf16` and `--precision fp32` compare
  // them (auto by default, as train and eval); the machine's product rate and the floors stay
  // float32's. --product times both anyway.
  Precision precision = Precision::kAuto;

  void check(const std::string& prefix) const;
};

struct BenchRow {
  std::string name;
  double seconds = 0;       // best of the repeats
  double rate = 0;          // achieved GFLOP/s or GB/s (0 when not meaningful)
  std::string rate_unit;    // "GFLOP/s", "GB/s" or ""
  double floor_seconds = 0; // what the machine allows (0 when no floor applies)
  std::string note;
};

struct BenchReport {
  double matmul_gflops = 0;    // measured float32 matrix-product rate (4096^3 or smaller)
  double copy_gbytes = 0;      // measured memory bandwidth (read + write of a large tensor)
  int threads = 0;
  std::string device;
  std::string precision = "fp32";  // of the rows' products (the resolved --precision)
  std::vector<BenchRow> rows;
  double peak_rss_mib = 0;     // the process's peak resident memory after all rows
  // Peak CPU tensor memory of the sequence-distance-matrix row beyond its inputs, in units of
  // its output matrix (0 on other devices); bench/tensor_memory.h says what is counted.
  double sequence_peak_over_output = 0;

  std::string format() const;
};

BenchReport run_benchmarks(const BenchOptions& options, const torch::Device& device);

// --product: one row, the median of `repeats` products (after one warm-up, so that the output's
// memory is already faulted in); matmul_gflops is that product's rate, copy_gbytes is 0.
BenchReport run_product_benchmark(const BenchOptions& options, const torch::Device& device);

}  // namespace seqmatchnet
