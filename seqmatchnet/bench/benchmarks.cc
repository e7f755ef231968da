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
#include <sstream>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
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

}  // namespace

BenchReport run_benchmarks(const BenchOptions& o, const torch::Device& device) {
  o.check("bench");
  torch::manual_seed(0);
  const torch::NoGradGuard no_grad;
  BenchReport report;
  report.threads = torch::get_num_threads();
  report.device = device.str();

  // The machine: matrix-product rate and copy bandwidth.
  {
    const int64_t n = 4096;
    const torch::Tensor a = torch::randn({n, n}, torch::TensorOptions().device(device)), b = torch::randn_like(a);
    torch::Tensor c;
    const double s = best_seconds(o.repeats, device, [&] { c = torch::matmul(a, b); });
    report.matmul_gflops = 2.0 * n * n * n / s / 1e9;
    const torch::Tensor big = torch::randn({int64_t{1} << 26}, torch::TensorOptions().device(device));  // 256 MiB
    torch::Tensor copy = torch::empty_like(big);
    const double sc = best_seconds(o.repeats, device, [&] { copy.copy_(big); });
    report.copy_gbytes = 2.0 * static_cast<double>(big.numel()) * 4 / sc / 1e9;
  }
  const double flop_rate = report.matmul_gflops * 1e9, byte_rate = report.copy_gbytes * 1e9;
  const double product_flops = 2.0 * o.n_ref * o.n_query * o.dim;
  const double matrix_bytes = 4.0 * o.n_ref * o.n_query;
  const auto add = [&](const std::string& name, double seconds, double work, const std::string& unit, double floor,
                       const std::string& note) {
    report.rows.push_back({name, seconds, work > 0 ? work / seconds / 1e9 : 0.0, unit, floor, note});
    spdlog::info("bench: {} {:.4f} s", name, seconds);
  };

  const torch::Tensor ref = unit_rows(o.n_ref, o.dim, device), qry = unit_rows(o.n_query, o.dim, device);
  const torch::Tensor ref_starts = window_starts(single_sequence_bounds(o.n_ref), o.seq_len);
  const torch::Tensor qry_starts = window_starts(single_sequence_bounds(o.n_query), o.seq_len);

  torch::Tensor frames;
  add("single-frame distance matrix", best_seconds(o.repeats, device, [&] { frames = frame_distance_matrix(ref, qry); }),
      product_flops, "GFLOP/s", product_flops / flop_rate, fmt::format("[{}, {}] x D={}", o.n_ref, o.n_query, o.dim));
  torch::Tensor aggregated;
  for (const auto& [label, aggregation] : {std::pair{"conv2d", Aggregation::kConv2d},
                                           std::pair{"shifted diagonal sum", Aggregation::kShiftedDiagonal}}) {
    add(fmt::format("sequence aggregation, {} + borders", label),
        best_seconds(o.repeats, device,
                     [&, aggregation = aggregation] {
                       const torch::Tensor valid = aggregation == Aggregation::kConv2d
                                                       ? conv2d_identity_aggregate(frames, o.seq_len)
                                                       : shifted_diagonal_aggregate(frames, o.seq_len);
                       aggregated = valid.index_select(0, ref_starts.to(device)).index_select(1, qry_starts.to(device));
                     }),
        2 * matrix_bytes, "GB/s", 2 * matrix_bytes / byte_rate, fmt::format("L={}", o.seq_len));
  }
  torch::Tensor sequences;
  add("sequence distance matrix (total)",
      best_seconds(o.repeats, device,
                   [&] { sequences = sequence_distance_matrix(ref, qry, ref_starts, qry_starts, o.seq_len); }),
      product_flops, "GFLOP/s", product_flops / flop_rate, "product + aggregation, blocked");
  frames = torch::Tensor();
  aggregated = torch::Tensor();
  add("top-K retrieval", best_seconds(o.repeats, device, [&] { retrieve_top_k(sequences, o.top_k); }), matrix_bytes,
      "GB/s", matrix_bytes / byte_rate, fmt::format("K={}", o.top_k));
  sequences = torch::Tensor();

  // Mining for one cache refresh and one training step, release defaults, on random frames.
  {
    const Traversal r = random_traversal(o.n_ref, o.dim), q = random_traversal(o.n_query, o.dim);
    TrainOptions t;
    t.seq_len = o.seq_len;
    const TrainingSet set = make_training_set(r, q, t.seq_len, 2.0, 10.0);
    NegativeMiner miner(set, t);
    std::vector<int64_t> chunk(std::min<size_t>(set.queries.size(), static_cast<size_t>(t.cache_refresh)));
    std::iota(chunk.begin(), chunk.end(), 0);
    SeqMatchTransform model = make_transform(TransformOptions{}, o.dim);
    model->to(device);
    std::mt19937_64 rng(1);
    std::vector<Triplet> triplets;
    add("mining, one cache refresh",
        best_seconds(o.repeats, device,
                     [&] {
                       const torch::Tensor re = embed_frames(model, r.descriptors, device);
                       const torch::Tensor qe = embed_frames(model, q.descriptors, device);
                       triplets = miner.mine(chunk, miner.mining_distances(chunk, re, qe), rng, nullptr);
                     }),
        0, "", 2.0 * (o.n_ref + o.n_query) * o.dim * o.dim / flop_rate,
        fmt::format("{} queries; floor: transforming all frames", chunk.size()));
    if (triplets.size() >= static_cast<size_t>(t.batch_size)) {
      const std::vector<Triplet> batch(triplets.begin(), triplets.begin() + t.batch_size);
      torch::optim::SGD sgd(model->parameters(), torch::optim::SGDOptions(t.lr).momentum(t.momentum));
      // Frames actually transformed: the distinct frames of the batch's windows (they overlap).
      std::set<int64_t> query_frames, reference_frames;
      for (const Triplet& b : batch) {
        for (int64_t t = 0; t < o.seq_len; ++t) {
          query_frames.insert(b.query - o.seq_len / 2 + t);
          reference_frames.insert(b.positive - o.seq_len / 2 + t);
          for (int64_t n : b.negatives) reference_frames.insert(n - o.seq_len / 2 + t);
        }
      }
      const auto frames_in_batch = static_cast<int64_t>(query_frames.size() + reference_frames.size());
      // Forward and the weight gradient; the inputs are data, so no input gradient is computed.
      const double step_flops = 2.0 * 2.0 * frames_in_batch * o.dim * o.dim;
      add("one training step",
          best_seconds(o.repeats, device,
                       [&] {
                         torch::AutoGradMode grad(true);
                         sgd.zero_grad();
                         batch_loss(model, set, batch, t.loss, t.hinge_margin(), device).backward();
                         sgd.step();
                       }),
          step_flops, "GFLOP/s", step_flops / flop_rate,
          fmt::format("{} queries, {} distinct frames", t.batch_size, frames_in_batch));
    }
  }

  if (o.epoch_frames > 0) {
    DataOptions data_options;
    data_options.synthetic.reference_frames = o.epoch_frames;
    data_options.synthetic.dim = o.dim;
    data_options.radius.eval = 4;
    data_options.radius.train_positive = 4;
    data_options.radius.train_negative = 20;
    const Dataset data = load_dataset(data_options);
    TrainerInputs in;
    in.data = &data;
    in.data_options = data_options;
    in.train.seq_len = o.seq_len;
    in.train.epochs = 1;
    in.device = device;
    in.run_dir = (std::filesystem::temp_directory_path() / ("seqmatchnet_bench_" + std::to_string(::getpid()))).string();
    const auto start = std::chrono::steady_clock::now();
    {
      torch::AutoGradMode grad(true);
      train_model(in);  // one run: an epoch is long enough to time once
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::filesystem::remove_all(in.run_dir);
    add("one training epoch (simulated route)", s, 0, "", 0,
        fmt::format("{} frames per traversal, D={}, release defaults", o.epoch_frames, o.dim));
  }
  report.peak_rss_mib = peak_rss_mib();
  return report;
}

std::string BenchReport::format() const {
  std::ostringstream s;
  s << fmt::format("device {}, {} threads: matrix product {:.1f} GFLOP/s, copy {:.1f} GB/s, peak RSS {:.0f} MiB\n",
                   device, threads, matmul_gflops, copy_gbytes, peak_rss_mib);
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
