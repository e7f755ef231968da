// seqmatchnet bench [--n-ref N] [--n-query M] [--dim D] [--seq-len L] [--top-k K] ...
// seqmatchnet bench --shortlist [--index flat|ivf|hnsw] [--k K] [--n-ref N] [--n-query M] ...

#include <iostream>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "seqmatchnet/bench/benchmarks.h"
#include "seqmatchnet/bench/shortlist_bench.h"
#include "seqmatchnet/runtime/device.h"

namespace seqmatchnet::cli {

namespace {

struct BenchArgs {
  BenchOptions options;
  std::string device = "cpu";
  int64_t threads = 0;
};

int run_bench(const BenchArgs& a) {
  const torch::Device device = resolve_device(a.device);
  configure_threads(a.threads);
  if (a.options.run_shortlist) {
    if (!device.is_cpu()) throw UserError("--shortlist: expected --device cpu (the FAISS index runs on the CPU)");
    std::cout << run_shortlist_benchmark(a.options).format() << std::flush;
  } else {
    std::cout << run_benchmarks(a.options, device).format() << std::flush;
  }
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = root.add_subcommand("bench", "Time distance matrices, aggregation, retrieval, mining and training");
  BenchOptions& o = a->options;
  cmd->add_option("--n-ref", o.n_ref, "Reference frames")->capture_default_str();
  cmd->add_option("--n-query", o.n_query, "Query frames")->capture_default_str();
  cmd->add_option("--dim", o.dim, "Descriptor dimension D")->capture_default_str();
  cmd->add_option("--seq-len", o.seq_len, "Sequence length L")->capture_default_str();
  cmd->add_option("--top-k", o.top_k, "K of top-K retrieval")->capture_default_str();
  cmd->add_option("--epoch-frames", o.epoch_frames, "Frames per traversal of the timed epoch (0 = skip)")
      ->capture_default_str();
  cmd->add_option("--online-map", o.online_map_frames, "Map frames of the online-localisation rows (0 = skip)")
      ->capture_default_str();
  cmd->add_option("--velocities", o.velocities, "Velocities of the velocity-tolerant aggregation row")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--repeats", o.repeats, "Timed runs per step (best reported)")->capture_default_str();
  cmd->add_flag("--shortlist", o.run_shortlist,
                "Instead: time the shortlist (FAISS top-K + sequence re-ranking) on a simulated route of --n-ref frames");
  add_choice_option(cmd, "--index", o.shortlist.index, "--shortlist: FAISS index (flat, ivf or hnsw)")
      ->capture_default_str();
  cmd->add_option("--k", o.shortlist.k, "--shortlist: candidates per query frame and list length")->capture_default_str();
  cmd->add_option("--nlist", o.shortlist.nlist, "--shortlist ivf: inverted lists (0 = 4 sqrt(N))")->capture_default_str();
  cmd->add_option("--nprobe", o.shortlist.nprobe, "--shortlist ivf: lists searched (0 = max(32, nlist / 4))")->capture_default_str();
  cmd->add_option("--hnsw-m", o.shortlist.m, "--shortlist hnsw: links per node")->capture_default_str();
  cmd->add_option("--ef-search", o.shortlist.ef_search, "--shortlist hnsw: search breadth")->capture_default_str();
  cmd->add_option("--exhaustive-limit-mib", o.exhaustive_limit_mib,
                  "--shortlist: also run the exhaustive matrix when it needs at most this many MiB")
      ->capture_default_str();
  cmd->add_option("--device", a->device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--threads", a->threads, "CPU threads (0 = every core)")->capture_default_str();
  cmd->callback([a, selected] { *selected = [a] { return run_bench(*a); }; });
}

}  // namespace seqmatchnet::cli
