// seqmatchnet bench [--n-ref N] [--n-query M] [--dim D] [--seq-len L] [--top-k K] [--precision fp32|bf16|auto] ...
// seqmatchnet bench --shortlist [--index flat|ivf|hnsw] [--k K] [--n-ref N] [--n-query M] ...
// seqmatchnet bench --product [--n-ref N] [--n-query M] [--dim D] [--repeats R]
// seqmatchnet bench --allreduce [--nproc N] [--allreduce-size S] [--repeats R]
// seqmatchnet bench --localize [--localize-maps 10000,100000,1000000] [--localize-models raw,transform,cnn]

#include <iostream>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "apps/local_workers.h"
#include "seqmatchnet/bench/allreduce_bench.h"
#include "seqmatchnet/bench/benchmarks.h"
#include "seqmatchnet/bench/describe_bench.h"
#include "seqmatchnet/bench/localize_bench.h"
#include "seqmatchnet/bench/shortlist_bench.h"
#include "seqmatchnet/distributed/world.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/runtime/device.h"

namespace seqmatchnet::cli {

namespace {

struct BenchArgs {
  BenchOptions options;
  std::string device = "cpu";
  int64_t threads = 0;
  bool allreduce = false;
  int nproc = 2;
  int64_t allreduce_size = 4096;
  std::string images, image_size;  // --images: the describe bench
  DescribeOptions describe;
  bool localize = false;  // --localize: the live localiser's per-frame latency
  LocalizeBenchOptions localize_options;
  std::vector<std::string> localize_models;
};

// --allreduce: starts --nproc local workers (or, inside a torchrun job, is one) and times the
// all-reduce of an S x S float32 tensor through Gloo; rank 0 prints the row.
int run_allreduce_bench(const BenchArgs& a) {
  const World world = world_from_environment();
  if (!world.distributed()) {
    if (a.nproc < 2) throw UserError("--nproc: expected 2 or more with --allreduce (an all-reduce needs peers)");
    LocalLaunch launch;
    launch.workers = a.nproc;
    launch.arguments = arguments_without_nproc(command_line());
    return run_local_workers(launch);
  }
  configure_threads(threads_per_worker(a.threads, world));
  Communicator comm(world, CommunicatorOptions{});
  const AllReduceTiming timing = time_all_reduce(comm, a.allreduce_size, a.allreduce_size, a.options.repeats);
  if (world.is_writer()) std::cout << timing.format() << std::flush;
  return 0;
}

int run_bench(const BenchArgs& a) {
  if (a.allreduce) return run_allreduce_bench(a);
  const torch::Device device = resolve_device(a.device);
  configure_threads(a.threads);
  if (a.localize) {
    LocalizeBenchOptions o = a.localize_options;
    if (!a.localize_models.empty()) {
      o.models.clear();
      for (const std::string& m : a.localize_models) o.models.push_back(parse_choice_or_throw<LocalizeBenchModel>(m, "--localize-models"));
    }
    o.precision = a.options.precision;
    o.seq_len = a.options.seq_len;
    std::cout << run_localize_benchmark(o).format() << std::flush;
    return 0;
  }
  if (!a.images.empty()) {
    DescribeOptions o = a.describe;
    if (!a.image_size.empty()) o.size = parse_image_size(a.image_size, "--image-size");
    if (!o.model.empty()) o.method = DescribeMethod::kModel;
    o.precision = a.options.precision;
    o.check("describe");
    std::cout << run_describe_benchmark(a.images, o, device, static_cast<int>(a.threads)).format() << std::flush;
    return 0;
  }
  if (a.options.run_product) {
    std::cout << run_product_benchmark(a.options, device).format() << std::flush;
  } else if (a.options.run_shortlist) {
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
  add_choice_option(cmd, "--precision", o.precision,
                    "Products of the default rows: fp32, bf16 or auto (runtime/precision.h; --product times both; "
                    "--images: the image model's, its forward timed in both where bf16 is native)")
      ->capture_default_str();
  cmd->add_flag("--product", o.run_product,
                "Instead: time one float32 matrix product [n-ref, dim] x [dim, n-query] (median of --repeats), the "
                "floor of `match` on that many frames; scripts/bench-match.sh runs both");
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
  cmd->add_option("--images", a->images,
                  "Time describe on these images (a folder, a .txt list or a video): decoding alone, with patchnorm, "
                  "and with --image-model its forward passes alone and the whole overlapped describe");
  cmd->add_option("--image-model", a->describe.model, "--images: a TorchScript image model to time");
  cmd->add_option("--image-size", a->image_size, "--images: resize to WIDTHxHEIGHT");
  cmd->add_option("--image-batch", a->describe.batch, "--images: images per forward pass")->capture_default_str();
  cmd->add_flag("--localize", a->localize,
                "Instead: the live localiser's latency per 64x32 frame (raw, transform, built-in CNN; tracking and "
                "global) on maps of --localize-maps frames, beside one forward pass and one matrix-vector product");
  cmd->add_option("--localize-maps", a->localize_options.map_frames, "--localize: map sizes")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--localize-models", a->localize_models, "--localize: raw, transform and / or cnn")->delimiter(',');
  cmd->add_option("--localize-frames", a->localize_options.frames, "--localize: frames timed per tracking row")
      ->capture_default_str();
  cmd->add_option("--localize-seconds", a->localize_options.global_seconds,
                  "--localize: time budget of a global row (at least 10 frames)")
      ->capture_default_str();
  cmd->add_flag("--allreduce", a->allreduce,
                "Instead: time one all-reduce of an S x S float32 gradient through Gloo among --nproc local workers");
  cmd->add_option("--nproc", a->nproc, "--allreduce: local workers")->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_option("--allreduce-size", a->allreduce_size, "--allreduce: S (4096: a D x D transform's gradient, 64 MiB)")
      ->check(CLI::Range(int64_t{1}, int64_t{65536}))
      ->capture_default_str();
  cmd->add_option("--device", a->device, "cpu or cuda")->capture_default_str();
  cmd->add_option("--threads", a->threads, "CPU threads (0 = every core)")->capture_default_str();
  cmd->callback([a, selected] { *selected = [a] { return run_bench(*a); }; });
}

}  // namespace seqmatchnet::cli
