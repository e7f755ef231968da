#include "seqmatchnet/bench/shortlist_bench.h"

#include <malloc.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/eval/recall.h"
#include "seqmatchnet/match/retrieval.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

namespace {

double elapsed(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A "VmHWM:" or "VmRSS:" line of /proc/self/status, in MiB (0 where unavailable).
double proc_status_mib(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) / 1024.0;  // kB
  }
  return 0;
}

// Resets VmHWM to the current VmRSS (Linux >= 4.0), so the next reading is this step's peak.
// The process keeps freed memory in its heap (common/allocator.h), which would let the shortlist
// reuse what simulating the route freed without raising VmHWM: hand it back to the kernel first.
bool reset_peak_memory() {
  malloc_trim(0);
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.close();
  return static_cast<bool>(clear);
}

double recall_at_1(const torch::Tensor& predictions, const Traversal& ref, const Traversal& qry, int64_t seq_len,
                   double radius) {
  const torch::Tensor has_window = window_starts(qry.seq_bounds, seq_len) >= 0;
  return compute_recall(predictions.slice(1, 0, 1), ref.positions, qry.positions, has_window, {1}, radius, {}).at(1);
}

double mib(double bytes) { return bytes / (1 << 20); }

}  // namespace

ShortlistBenchReport run_shortlist_benchmark(const BenchOptions& o) {
  o.check("bench");
  o.shortlist.check("bench");
  const torch::NoGradGuard no_grad;
  ShortlistBenchReport report;
  report.n_ref = o.n_ref;
  report.dim = o.dim;
  report.seq_len = o.seq_len;
  report.shortlist = o.shortlist;
  report.threads = torch::get_num_threads();

  auto start = std::chrono::steady_clock::now();
  DataOptions data_options;
  data_options.synthetic.reference_frames = o.n_ref;
  data_options.synthetic.dim = o.dim;
  const Dataset data = load_dataset(data_options);
  const int64_t n_query = std::min(o.n_query, data.query.size());
  const Traversal& ref = data.reference;
  const Traversal qry = data.query.slice(0, n_query);
  report.n_query = n_query;
  const torch::Tensor ref_x = l2_normalise(ref.descriptors), qry_x = l2_normalise(qry.descriptors);
  report.simulate_seconds = elapsed(start);
  spdlog::info("bench shortlist: simulated {} reference and {} query frames in {:.1f} s", o.n_ref, n_query,
               report.simulate_seconds);

  report.peak_was_reset = reset_peak_memory();
  report.peak_before_mib = proc_status_mib("VmHWM");
  start = std::chrono::steady_clock::now();
  const Retrieval top =
      shortlist_retrieve(ref_x, qry_x, ref.seq_bounds, qry.seq_bounds, o.seq_len, o.shortlist, &report.stats);
  report.total_seconds = elapsed(start);
  report.peak_after_mib = proc_status_mib("VmHWM");
  const double radius = 2.0 * data_options.synthetic.frame_spacing;
  report.recall_at_1 = recall_at_1(top.indices, ref, qry, o.seq_len, radius);

  if (mib(4.0 * static_cast<double>(o.n_ref) * static_cast<double>(n_query)) <= static_cast<double>(o.exhaustive_limit_mib)) {
    start = std::chrono::steady_clock::now();
    const torch::Tensor distances = sequence_distance_matrix(ref_x, qry_x, window_starts(ref.seq_bounds, o.seq_len),
                                                             window_starts(qry.seq_bounds, o.seq_len), o.seq_len);
    const Retrieval exact = retrieve_top_k(distances, 1);
    report.exhaustive_seconds = elapsed(start);
    report.exhaustive_recall_at_1 = recall_at_1(exact.indices, ref, qry, o.seq_len, radius);
  }
  return report;
}

std::string ShortlistBenchReport::format() const {
  const ShortlistStats& s = stats;
  const double structures = static_cast<double>(s.index_bytes + s.working_bytes + s.output_bytes);
  const double proportional = 12.0 * static_cast<double>(n_ref + n_query) * static_cast<double>(shortlist.k);
  const double matrix = 4.0 * static_cast<double>(n_ref) * static_cast<double>(n_query);
  std::ostringstream out;
  out << fmt::format("shortlist ({}, k = {}) on a simulated route: N = {} reference, M = {} query frames, D = {}, "
                     "L = {}, {} threads\n",
                     choice_name(shortlist.index), shortlist.k, n_ref, n_query, dim, seq_len, threads);
  out << fmt::format("  time     build {:.2f} s, search {:.2f} s, re-rank {:.2f} s, total {:.2f} s "
                     "(simulating the route: {:.1f} s)\n",
                     s.build_seconds, s.search_seconds, s.rerank_seconds, total_seconds, simulate_seconds);
  out << fmt::format("  work     {:.0f} candidate windows re-ranked per query\n",
                     static_cast<double>(s.candidates) / static_cast<double>(std::max<int64_t>(n_query, 1)));
  out << fmt::format("  memory   structures {:.1f} MiB (index {:.1f}, search chunk {:.1f}, output {:.1f})\n",
                     mib(structures), mib(static_cast<double>(s.index_bytes)), mib(static_cast<double>(s.working_bytes)),
                     mib(static_cast<double>(s.output_bytes)));
  out << fmt::format("           (N+M)K x 12 B = {:.1f} MiB;  N x M x 4 B (exhaustive matrix) = {:.1f} MiB\n",
                     mib(proportional), mib(matrix));
  out << fmt::format("           peak RSS (VmHWM) {:.0f} MiB before, {:.0f} MiB after: +{:.0f} MiB{}\n", peak_before_mib,
                     peak_after_mib, peak_after_mib - peak_before_mib,
                     peak_was_reset ? "" : " (peak not reset: 'before' includes simulating the route)");
  if (exhaustive_recall_at_1 >= 0) {
    out << fmt::format("  recall   R@1 shortlist {:.4f}, exhaustive {:.4f} ({:+.4f}); exhaustive took {:.2f} s\n",
                       recall_at_1, exhaustive_recall_at_1, recall_at_1 - exhaustive_recall_at_1, exhaustive_seconds);
  } else {
    out << fmt::format("  recall   R@1 shortlist {:.4f}; exhaustive skipped (its matrix exceeds --exhaustive-limit-mib)\n",
                       recall_at_1);
  }
  return out.str();
}

}  // namespace seqmatchnet
