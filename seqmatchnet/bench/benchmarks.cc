#include "seqmatchnet/bench/benchmarks.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <cstdlib>
#include <sstream>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/bench/tensor_memory.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/match/retrieval.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/train/loss.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/trainer.h"

namespace seqmatchnet {

void BenchOptions::check(const std::string& p) const {
  require(n_ref >= seq_len && n_query >= seq_len, p, "n-ref", "n-ref and n-query >= seq-len");
  require(dim >= 1, p, "dim", "a dimension >= 1");
  require(seq_len >= 1, p, "seq-len", "a sequence length >= 1");
  require(top_k >= 1, p, "top-k", "K >= 1");
  require(epoch_frames == 0 || epoch_frames >= 100, p, "epoch-frames", "0 (skip) or >= 100 frames");
  require(repeats >= 1, p, "repeats", "at least one repeat");
  require(online_map_frames == 0 || online_map_frames >= seq_len, p, "online-map", "0 (skip) or >= seq-len frames");
  check_velocities(velocities, p, "velocities");
  require(exhaustive_limit_mib >= 0, p, "exhaustive-limit-mib", "a size in MiB >= 0");
}

namespace {

void synchronise(const torch::Device& device) {
  if (device.is_cuda()) torch::cuda::synchronize();
}

// Best wall time of `repeats` runs of `work` (after one warm-up run).
double best_seconds(int64_t repeats, const torch::Device& device, const std::function<void()>& work) {
  work();
  synchronise(device);
  double best = std::numeric_limits<double>::infinity();
  for (int64_t r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    work();
    synchronise(device);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

torch::Tensor unit_rows(int64_t n, int64_t d, const torch::Device& device) {
  return l2_normalise(torch::randn({n, d}, torch::TensorOptions().device(device)));
}

Traversal random_traversal(int64_t n, int64_t d) {
  Traversal t;
  t.name = "bench";
  t.descriptors = torch::randn({n, d});
  t.positions = torch::arange(n, torch::kFloat64).view({n, 1});
  t.seq_bounds = single_sequence_bounds(n);
  return t;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// What every row needs: the options, the device, the machine's measured rates (the floors) and
// the report the rows are added to.
class Bench {
 public:
  Bench(const BenchOptions& o, const torch::Device& device, BenchReport& report)
      : o(o), device(device), flop_rate(report.matmul_gflops * 1e9), byte_rate(report.copy_gbytes * 1e9),
        report_(report) {}

  // Best wall time of `work` over the options' repeats.
  double time(const std::function<void()>& work) const { return best_seconds(o.repeats, device, work); }

  void add(const std::string& name, double seconds, double work, const std::string& unit, double floor,
           const std::string& note) {
    report_.rows.push_back({name, seconds, work > 0 ? work / seconds / 1e9 : 0.0, unit, floor, note});
    spdlog::info("bench: {} {:.4f} s", name, seconds);
  }

  const BenchOptions& o;
  const torch::Device device;
  const double flop_rate, byte_rate;

 private:
  BenchReport& report_;
};

// The machine: matrix-product rate and copy bandwidth, the floors of every later row. The product
// is float32's as the retrievers compute it (runtime/precision.h: oneDNN's matmul on AVX-512 CPUs,
// 1.8x LibTorch's BLAS with the AVX2 kernels on a Zen 5 EPYC), so that the floors are the product
// this build uses.
void measure_machine(const BenchOptions& o, const torch::Device& device, BenchReport& report) {
  const int64_t n = 4096;
  const torch::Tensor a = torch::randn({n, n}, torch::TensorOptions().device(device)), b = torch::randn_like(a);
  torch::Tensor c;
  const ProductPrecisionScope fp32(Precision::kFp32);
  const double s = best_seconds(o.repeats, device, [&] { c = seqmatchnet::product(a, b.t()); });  // as a @ query^T
  report.matmul_gflops = 2.0 * n * n * n / s / 1e9;
  const torch::Tensor big = torch::randn({int64_t{1} << 26}, torch::TensorOptions().device(device));  // 256 MiB
  torch::Tensor copy = torch::empty_like(big);
  const double sc = best_seconds(o.repeats, device, [&] { copy.copy_(big); });
  report.copy_gbytes = 2.0 * static_cast<double>(big.numel()) * 4 / sc / 1e9;
}

// Random unit descriptors of both traversals and their window starts, shared by the matrix rows.
struct MatrixInputs {
  torch::Tensor ref, qry, ref_starts, qry_starts;
  double product_flops = 0;  // of the N x M x D frame product
  double matrix_bytes = 0;   // of one N x M float matrix
};

MatrixInputs random_matrix_inputs(const BenchOptions& o, const torch::Device& device) {
  MatrixInputs in;
  in.ref = unit_rows(o.n_ref, o.dim, device);
  in.qry = unit_rows(o.n_query, o.dim, device);
  in.ref_starts = window_starts(single_sequence_bounds(o.n_ref), o.seq_len);
  in.qry_starts = window_starts(single_sequence_bounds(o.n_query), o.seq_len);
  in.product_flops = 2.0 * o.n_ref * o.n_query * o.dim;
  in.matrix_bytes = 4.0 * o.n_ref * o.n_query;
  return in;
}

torch::Tensor bench_frame_distance(Bench& bench, const MatrixInputs& in) {
  const BenchOptions& o = bench.o;
  torch::Tensor frames;
  bench.add("single-frame distance matrix", bench.time([&] { frames = frame_distance_matrix(in.ref, in.qry); }),
            in.product_flops, "GFLOP/s", in.product_flops / bench.flop_rate,
            fmt::format("[{}, {}] x D={}", o.n_ref, o.n_query, o.dim));
  return frames;
}

// Both aggregations of the frame matrix into sequence distances, border windows included.
void bench_sequence_aggregation(Bench& bench, const MatrixInputs& in, const torch::Tensor& frames) {
  const BenchOptions& o = bench.o;
  torch::Tensor aggregated;
  for (const auto& [label, aggregation] : {std::pair{"conv2d", Aggregation::kConv2d},
                                           std::pair{"shifted diagonal sum", Aggregation::kShiftedDiagonal}}) {
    bench.add(fmt::format("sequence aggregation, {} + borders", label),
              bench.time([&, aggregation = aggregation] {
                const torch::Tensor valid = aggregation == Aggregation::kConv2d
                                                ? conv2d_identity_aggregate(frames, o.seq_len)
                                                : shifted_diagonal_aggregate(frames, o.seq_len);
                aggregated = valid.index_select(0, in.ref_starts.to(bench.device))
                                 .index_select(1, in.qry_starts.to(bench.device));
              }),
              2 * in.matrix_bytes, "GB/s", 2 * in.matrix_bytes / bench.byte_rate, fmt::format("L={}", o.seq_len));
  }
}

// The velocity-tolerant aggregation (match/velocity.h) of the same frame matrix: one shifted
// aggregation, gather and running minimum per slope. Its budget is (slopes + 1) x the v = 1
// shifted row just above (the last row of the report so far).
void bench_velocity_aggregation(Bench& bench, const MatrixInputs& in, const torch::Tensor& frames, double unit_seconds) {
  const BenchOptions& o = bench.o;
  const std::vector<SlopeWindow> windows = slope_windows(o.velocities, o.seq_len);
  std::vector<torch::Tensor> rows;
  for (const SlopeWindow& w : windows) {
    rows.push_back(slope_window_starts(single_sequence_bounds(o.n_ref), w).clamp_min(0).to(bench.device));
  }
  const torch::Tensor cols = in.qry_starts.to(bench.device);
  torch::Tensor best;
  const double seconds = bench.time([&] {
    best = torch::Tensor();
    for (size_t s = 0; s < windows.size(); ++s) {
      const torch::Tensor g = slope_aggregate(frames, windows[s], Aggregation::kShiftedDiagonal)
                                  .index_select(0, rows[s])
                                  .index_select(1, cols);
      best = best.defined() ? torch::minimum(best, g) : g;
    }
  });
  const auto slopes = static_cast<double>(windows.size());
  std::string list;
  for (double v : o.velocities) list += (list.empty() ? "" : ",") + fmt::format("{:g}", v);
  bench.add(fmt::format("sequence aggregation, {} velocities + borders", windows.size()), seconds,
            (2 * slopes + 1) * in.matrix_bytes, "GB/s", (2 * slopes + 1) * in.matrix_bytes / bench.byte_rate,
            fmt::format("v={}: {:.2f}x the v=1 shifted row (budget {:g}x)", list, seconds / unit_seconds, slopes + 1));
}

// The blocked product + aggregation, with its peak tensor memory (on the CPU) beyond the inputs.
torch::Tensor bench_sequence_distance(Bench& bench, const MatrixInputs& in, BenchReport& report) {
  const BenchOptions& o = bench.o;
  torch::Tensor sequences;
  const size_t bytes_before = tensor_bytes_now();
  reset_tensor_peak();
  const double seconds = bench.time([&] {
    sequences = torch::Tensor();  // so that a repeat does not hold the previous result
    sequences = sequence_distance_matrix(in.ref, in.qry, in.ref_starts, in.qry_starts, o.seq_len);
  });
  const bool cpu = bench.device.is_cpu();
  const double peak_over_output = cpu ? static_cast<double>(tensor_bytes_peak() - bytes_before) / in.matrix_bytes : 0;
  bench.add("sequence distance matrix (total)", seconds, in.product_flops, "GFLOP/s",
            in.product_flops / bench.flop_rate,
            cpu ? fmt::format("product + aggregation, blocked; peak tensor memory {:.2f}x the output", peak_over_output)
                : "product + aggregation, blocked");
  report.sequence_peak_over_output = peak_over_output;
  return sequences;
}

void bench_top_k(Bench& bench, const MatrixInputs& in, const torch::Tensor& sequences) {
  const int64_t k = bench.o.top_k;
  bench.add("top-K retrieval", bench.time([&] { retrieve_top_k(sequences, k); }), in.matrix_bytes, "GB/s",
            in.matrix_bytes / bench.byte_rate, fmt::format("K={}", k));
}

// Random traversals with release-default training options, for the mining and step rows.
struct TrainingFixture {
  TrainingFixture(const BenchOptions& o, const torch::Device& device)
      : ref(random_traversal(o.n_ref, o.dim)), qry(random_traversal(o.n_query, o.dim)), train(with_seq_len(o.seq_len)),
        set(make_training_set(ref, qry, train.seq_len, 2.0, 10.0)), model(make_transform(ModelOptions{}, o.dim)) {
    model->to(device);
  }
  static TrainOptions with_seq_len(int64_t seq_len) {
    TrainOptions t;
    t.seq_len = seq_len;
    return t;
  }
  const Traversal ref, qry;
  const TrainOptions train;
  const TrainingSet set;
  SeqMatchTransform model;
};

// Mining for one cache refresh; returns the mined triplets for the training-step row.
std::vector<Triplet> bench_mining_refresh(Bench& bench, TrainingFixture& f) {
  const BenchOptions& o = bench.o;
  NegativeMiner miner(f.set, f.train);
  std::vector<int64_t> chunk(std::min<size_t>(f.set.queries.size(), static_cast<size_t>(f.train.cache_refresh)));
  std::iota(chunk.begin(), chunk.end(), 0);
  std::mt19937_64 rng(1);
  std::vector<Triplet> triplets;
  bench.add("mining, one cache refresh",
            bench.time([&] { triplets = miner.mine(chunk, miner.refresh(f.model, chunk, bench.device), rng, nullptr); }),
            0, "", 2.0 * (o.n_ref + std::min<double>(o.n_query, chunk.size() * o.seq_len)) * o.dim * o.dim / bench.flop_rate,
            fmt::format("{} queries; floor: transforming the reference frames and the chunk's query frames", chunk.size()));
  return triplets;
}

// Frames one batch actually transforms: the distinct frames of its windows (they overlap).
int64_t distinct_frames(const std::vector<Triplet>& batch, int64_t seq_len) {
  std::set<int64_t> query_frames, reference_frames;
  for (const Triplet& b : batch) {
    for (int64_t t = 0; t < seq_len; ++t) {
      query_frames.insert(b.query - seq_len / 2 + t);
      reference_frames.insert(b.positive - seq_len / 2 + t);
      for (int64_t n : b.negatives) reference_frames.insert(n - seq_len / 2 + t);
    }
  }
  return static_cast<int64_t>(query_frames.size() + reference_frames.size());
}

// One SGD step on the first batch of mined triplets (no row when too few were mined).
void bench_training_step(Bench& bench, TrainingFixture& f, const std::vector<Triplet>& triplets) {
  const TrainOptions& t = f.train;
  if (triplets.size() < static_cast<size_t>(t.batch_size)) return;
  const std::vector<Triplet> batch(triplets.begin(), triplets.begin() + t.batch_size);
  torch::optim::SGD sgd(f.model->parameters(), torch::optim::SGDOptions(t.lr).momentum(t.momentum));
  const int64_t frames_in_batch = distinct_frames(batch, bench.o.seq_len);
  // Forward and the weight gradient; the inputs are data, so no input gradient is computed.
  const double step_flops = 2.0 * 2.0 * frames_in_batch * bench.o.dim * bench.o.dim;
  bench.add("one training step",
            bench.time([&] {
              torch::AutoGradMode grad(true);
              sgd.zero_grad();
              batch_loss(f.model, f.set, batch, t.loss, t.hinge_margin(), bench.device).backward();
              sgd.step();
            }),
            step_flops, "GFLOP/s", step_flops / bench.flop_rate,
            fmt::format("{} queries, {} distinct frames", t.batch_size, frames_in_batch));
}

// One whole training epoch on a simulated route, timed once (an epoch is long enough).
void bench_training_epoch(Bench& bench, Precision precision) {
  const BenchOptions& o = bench.o;
  DataOptions data_options;
  data_options.synthetic.reference_frames = o.epoch_frames;
  data_options.synthetic.dim = o.dim;
  data_options.radius.eval = 4;
  data_options.radius.train_positive = 4;
  data_options.radius.train_negative = 20;
  const Dataset data = load_dataset(data_options);
  TrainerInputs in;
  in.data = &data;
  in.train.seq_len = o.seq_len;
  in.train.epochs = 1;
  in.train.precision = precision;
  in.device = bench.device;
  in.run_dir = (std::filesystem::temp_directory_path() / ("seqmatchnet_bench_" + std::to_string(::getpid()))).string();
  const auto start = std::chrono::steady_clock::now();
  {
    torch::AutoGradMode grad(true);
    train_model(in);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove_all(in.run_dir);
  bench.add("one training epoch (simulated route)", s, 0, "", 0,
            fmt::format("{} frames per traversal, D={}, release defaults", o.epoch_frames, o.dim));
}

// Online localisation (the paper's test-time mode): one new query frame through the model and
// matched against the map, measured against one matrix-vector product over the map.
void bench_online_localisation(Bench& bench) {
  const BenchOptions& o = bench.o;
  const torch::Device& device = bench.device;
  const int64_t n = o.online_map_frames;
  const torch::Tensor map = unit_rows(n, o.dim, device);
  const double map_bytes = 4.0 * n * o.dim;
  const torch::Tensor frame = unit_rows(1, o.dim, device)[0];
  torch::Tensor dots;
  const int64_t repeats = std::max<int64_t>(o.repeats, 5);
  const double matvec = best_seconds(repeats, device, [&] { dots = torch::mv(map, frame); });
  bench.add("matrix-vector product over the map", matvec, map_bytes, "GB/s", map_bytes / bench.byte_rate,
            fmt::format("[{}, {}]", n, o.dim));
  OnlineLocalizer localizer(map, single_sequence_bounds(n), o.seq_len);
  SeqMatchTransform model = make_transform(ModelOptions{}, o.dim);
  model->to(device);
  const torch::Tensor raw = torch::randn({1, o.dim}, torch::TensorOptions().device(device));
  for (int64_t i = 0; i < o.seq_len; ++i) localizer.localize(frame, 1);  // a full window from here on
  bench.add("online localisation of one query frame",
            best_seconds(repeats, device, [&] { localizer.localize(model->forward(raw)[0], 1); }), map_bytes, "GB/s",
            matvec, fmt::format("map of {} frames, L={}, transform + match; floor: the matrix-vector product", n, o.seq_len));
}

// What every benchmark run starts with: checked options, a fixed seed, and the report's
// threads and device.
BenchReport start_report(const BenchOptions& o, const torch::Device& device) {
  o.check("bench");
  torch::manual_seed(0);
  BenchReport report;
  report.threads = torch::get_num_threads();
  report.device = device.str();
  return report;
}

}  // namespace

BenchReport run_benchmarks(const BenchOptions& o, const torch::Device& device) {
  const torch::NoGradGuard no_grad;
  BenchReport report = start_report(o, device);
  measure_machine(o, device, report);
  Bench bench(o, device, report);
  const Precision precision = resolve_precision(o.precision, device);
  const ProductPrecisionScope scope(precision);
  report.precision = choice_name(precision);

  track_tensor_memory();
  const MatrixInputs in = random_matrix_inputs(o, device);
  torch::Tensor frames = bench_frame_distance(bench, in);
  bench_sequence_aggregation(bench, in, frames);
  bench_velocity_aggregation(bench, in, frames, report.rows.back().seconds);
  torch::Tensor sequences = bench_sequence_distance(bench, in, report);
  frames = torch::Tensor();
  bench_top_k(bench, in, sequences);
  sequences = torch::Tensor();

  {
    TrainingFixture fixture(o, device);
    const std::vector<Triplet> triplets = bench_mining_refresh(bench, fixture);
    bench_training_step(bench, fixture, triplets);
  }
  if (o.epoch_frames > 0) bench_training_epoch(bench, precision);
  if (o.online_map_frames > 0) bench_online_localisation(bench);
  report.peak_rss_mib = peak_rss_mib();
  return report;
}

namespace product_bench_detail {

// Which code computes a product in `precision` on this machine's CPU, as product() picks it.
std::string product_kernel(Precision precision, bool through_libtorch) {
  if (through_libtorch) return "LibTorch's matmul (BLAS)";
  if (precision == Precision::kFp32) {
    return onednn_fp32_matmul_preferred() ? "oneDNN's AVX-512 matmul, as match uses it" : "LibTorch's matmul (BLAS)";
  }
  return onednn_bf16_matmul_available() ? "oneDNN's bf16 matmul, float32 results" : "LibTorch's bf16 matmul";
}

}  // namespace product_bench_detail

BenchReport run_product_benchmark(const BenchOptions& o, const torch::Device& device) {
  const torch::NoGradGuard no_grad;
  BenchReport report = start_report(o, device);
  report.precision = "fp32 and bf16, one row each";
  // Both precisions (runtime/precision.h), each as frame_distance_matrix computes its product. A
  // CPU without bf16 instructions emulates bf16 some 55x slower than float32 (measured: 0.9 GFLOP/s
  // on a Zen 1 EPYC against float32's 49.7), so there it is timed on an eighth of each side. Where
  // oneDNN replaces LibTorch's float32 product (AVX-512 CPUs), LibTorch's is timed too: the reason.
  const bool bf16_emulated = resolve_precision(Precision::kAuto, device) != Precision::kBf16;
  struct Variant {
    Precision precision;
    bool through_libtorch;
  };
  std::vector<Variant> variants{{Precision::kFp32, false}, {Precision::kBf16, false}};
  if (device.is_cpu() && onednn_fp32_matmul_preferred()) variants.push_back({Precision::kFp32, true});
  for (const Variant& variant : variants) {
    const Precision precision = variant.precision;
    const bool reduced = precision == Precision::kBf16 && bf16_emulated;
    const int64_t n_ref = reduced ? std::max<int64_t>(1, o.n_ref / 8) : o.n_ref;
    const int64_t n_query = reduced ? std::max<int64_t>(1, o.n_query / 8) : o.n_query;
    const torch::Tensor ref = unit_rows(n_ref, o.dim, device), qry = unit_rows(n_query, o.dim, device);
    const double flops = 2.0 * n_ref * n_query * o.dim;
    const ProductPrecisionScope scope(precision);
    const auto multiply = [&] {
      return variant.through_libtorch ? torch::matmul(ref, qry.t()) : seqmatchnet::product(ref, qry.t());
    };
    torch::Tensor dot = multiply();  // warm-up: faults the output's memory in
    synchronise(device);
    std::vector<double> seconds;
    for (int64_t r = 0; r < o.repeats; ++r) {
      dot = torch::Tensor();  // so that the next product reuses this one's memory
      const auto start = std::chrono::steady_clock::now();
      dot = multiply();
      synchronise(device);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];
    if (precision == Precision::kFp32 && !variant.through_libtorch) report.matmul_gflops = flops / median / 1e9;
    const std::string kernel =
        device.is_cpu() ? "; " + product_bench_detail::product_kernel(precision, variant.through_libtorch) : "";
    report.rows.push_back({fmt::format("matrix product [{}, {}] x [{}, {}] {}{}", n_ref, o.dim, o.dim, n_query,
                                       choice_name(precision),
                                       reduced ? " (emulated)" : variant.through_libtorch ? " (LibTorch)" : ""),
                           median, flops / median / 1e9, "GFLOP/s", 0.0,
                           fmt::format("median of {}; fastest {:.4f} s, slowest {:.4f} s{}{}", seconds.size(),
                                       seconds.front(), seconds.back(), kernel,
                                       reduced ? "; no bf16 instructions: timed on 1/8 of each side" : "")});
  }
  report.rows[1].note += fmt::format("; precision auto picks {} here (bf16 instructions: {})",
                                         choice_name(resolve_precision(Precision::kAuto, device)),
                                         cpu_bf16_features().flags());
  report.peak_rss_mib = peak_rss_mib();
  return report;
}

std::string BenchReport::format() const {
  std::ostringstream s;
  const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
  const std::string copy = copy_gbytes > 0 ? fmt::format(", copy {:.1f} GB/s", copy_gbytes) : "";
  s << fmt::format("device {}, {} threads (OMP_WAIT_POLICY={}): matrix product {:.1f} GFLOP/s{}, peak RSS {:.0f} MiB; "
                   "rows' products in {}\n",
                   device, threads, wait_policy ? wait_policy : "unset", matmul_gflops, copy, peak_rss_mib, precision);
  s << fmt::format("{:<52} {:>10} {:>16} {:>10} {:>8}  {}\n", "step", "seconds", "rate", "floor s", "x floor", "");
  for (const BenchRow& r : rows) {
    const std::string rate = r.rate > 0 ? fmt::format("{:.1f} {}", r.rate, r.rate_unit) : "";
    const std::string floor = r.floor_seconds > 0 ? fmt::format("{:.4f}", r.floor_seconds) : "";
    const std::string ratio = r.floor_seconds > 0 ? fmt::format("{:.2f}", r.seconds / r.floor_seconds) : "";
    s << fmt::format("{:<52} {:>10.4f} {:>16} {:>10} {:>8}  {}\n", r.name, r.seconds, rate, floor, ratio, r.note);
  }
  return s.str();
}

}  // namespace seqmatchnet
