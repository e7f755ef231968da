// seqmatchnet match --reference R --query Q [--checkpoint FILE | --model FILE.pt] [--seq-len L]
//                   [--top-k K [--shortlist flat|ivf|hnsw] | --online] [--aggregation shifted|conv2d]
//                   [--velocities 1,1.5,2] [--reference-positions FILE] [--radius R] --out FILE
//
// With --top-k or --online, <out>_confidence holds each query frame's match confidence
// (eval/precision_recall.h: best distance / best distance outside --radius of the best match,
// lower = more certain), read off the first kConfidenceRanks ranks whatever K is. The radius
// is the model's run config's data.radius.eval when --radius is not given, so that the
// confidence is on the scale of that run's precision-recall and thresholds.

#include <algorithm>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "seqmatchnet/common/allocator.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/eval/precision_recall.h"
#include "seqmatchnet/experiment/image_sources.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/match/retriever.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/runtime/device.h"
#include "seqmatchnet/runtime/precision.h"
#include "seqmatchnet/model/checkpoint.h"

namespace seqmatchnet::cli {

namespace {

struct MatchArgs {
  std::string reference, query, reference_bounds, query_bounds;
  std::string checkpoint, model;
  int64_t seq_len = 0;
  int64_t top_k = 0;
  bool online = false;
  bool shortlist = false;  // --shortlist given: top-K through the FAISS shortlist (else exhaustive)
  ShortlistIndex shortlist_index = ShortlistIndex::kFlat;
  Aggregation aggregation = Aggregation::kShiftedDiagonal;
  std::vector<double> velocities = {1.0};
  std::string reference_positions;  // "" = frame index
  bool radius_given = false;
  double radius = 0;                // --radius; 0 = not given: the model's run's, else kDefaultRadius
  std::string out;
  std::string device = "cpu";
  int64_t threads = 0;
  // Images instead of descriptor files: described (and cached) as data.*.images are.
  std::string reference_images, query_images, image_size;
  Precision precision = Precision::kAuto;  // of the distance products (runtime/precision.h)
  DescribeOptions describe;
};

// --reference-images / --query-images: the traversal's descriptor file, described now or
// found in the cache; `given` is the descriptor file option, which must then be empty.
std::string descriptors_of_images(const std::string& images, const std::string& given, const char* option,
                                  DescribeOptions options, const std::string& size, const torch::Device& device) {
  if (!given.empty()) throw UserError(std::string(option) + ": give descriptors or images of the traversal, not both");
  if (!size.empty()) options.size = parse_image_size(size, "--image-size");
  if (!options.model.empty()) options.method = DescribeMethod::kModel;
  options.check("describe");
  return cached_image_descriptors(images, options, device);
}

// Ranks the confidence looks for a rival place among, as eval does with its default largest
// Recall@N: a best match's neighbours within the radius take the first ranks, so K = 1 or 3
// would rarely reach a rival.
constexpr int64_t kConfidenceRanks = 100;

// The confidence's radius without --radius and without a model that records one: data.radius.eval's default.
constexpr double kDefaultRadius = RadiusOptions{}.eval;

// FILE.npy -> FILE<suffix>.npy, e.g. FILE_distances.npy (also for .h5 and file.h5:/dataset).
std::string suffixed_path(const std::string& out, const std::string& suffix) {
  const auto colon = out.find(':');
  const std::string file = colon == std::string::npos ? out : out.substr(0, colon);
  const std::filesystem::path p(file);
  const std::string renamed = (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
  return colon == std::string::npos ? renamed : renamed + out.substr(colon);
}

// Both traversals through the model of --model or --checkpoint (raw, L2-normalised descriptors
// without either); `seq_len` becomes the model's training L unless --seq-len is given.
struct EmbeddedPair {
  EmbeddedTraversal reference, query;
  int64_t seq_len = 5;
  std::optional<double> model_radius;  // data.radius.eval of the model's training run, when recorded
};

EmbeddedPair embed_pair(const MatchArgs& a, Traversal& reference, Traversal& query, const torch::Device& device) {
  EmbeddedPair out;
  torch::Tensor ref, qry;
  if (!a.model.empty()) {
    const TorchScriptTransform model(a.model);
    require_input_dim(a.model, model.in_dim(), a.reference, reference.dim());
    out.seq_len = model.seq_len();
    out.model_radius = config_eval_radius(model.metadata().provenance.training_config);
    ref = model.embed(reference.descriptors).to(device);
    qry = model.embed(query.descriptors).to(device);
  } else {
    SeqMatchTransform model{nullptr};
    if (!a.checkpoint.empty()) {
      const LoadedCheckpoint loaded = load_model(a.checkpoint, device);
      model = require_transform(loaded, a.checkpoint, "seqmatchnet match");
      out.seq_len = loaded.state.seq_len;
      out.model_radius = checkpoint_eval_radius(loaded.state);
      require_input_dim(a.checkpoint, model->in_dim(), a.reference, reference.dim());
    }
    if (!model && device.is_cpu()) {
      // Raw descriptors, read only for this: normalised where they lie rather than copied.
      ref = l2_normalise_(reference.descriptors);
      qry = l2_normalise_(query.descriptors);
    } else {
      ref = embed_frames(model, reference.descriptors, device);
      qry = embed_frames(model, query.descriptors, device);
    }
  }
  if (a.seq_len > 0) out.seq_len = a.seq_len;
  out.reference = {ref, reference.seq_bounds};
  out.query = {qry, query.seq_bounds};
  return out;
}

RetrieverOptions retriever_options(const MatchArgs& a, int64_t seq_len) {
  if (a.online && a.shortlist) throw UserError("--online and --shortlist: give one of them, not both");
  if (a.shortlist && a.top_k <= 0) {
    throw UserError("--shortlist: expected --top-k K as well (the shortlist yields top-K lists, not a matrix)");
  }
  RetrieverOptions o;
  o.mode = a.online ? RetrievalMode::kOnline : a.shortlist ? RetrievalMode::kShortlist : RetrievalMode::kExhaustive;
  o.seq_len = seq_len;
  o.aggregation = a.aggregation;
  check_velocities(a.velocities, "", "--velocities");
  o.velocities = a.velocities;
  if (a.shortlist) {
    o.shortlist.enabled = true;
    o.shortlist.index = a.shortlist_index;
    o.shortlist.k = a.top_k;
  }
  return o;
}

int run_match(const MatchArgs& given) {
  MatchArgs a = given;
  if (!a.checkpoint.empty() && !a.model.empty()) throw UserError("--checkpoint and --model: give one of them, not both");
  const torch::Device device = resolve_device(a.device);
  configure_threads(a.threads);
  const Precision precision = resolve_precision(a.precision, device);
  const ProductPrecisionScope precision_scope(precision);
  spdlog::info("products in {} (--precision {}; this CPU's bf16 instructions: {})", precision_description(precision, device),
               choice_name(a.precision), cpu_bf16_features().flags());
  if (a.radius_given && !(a.radius > 0)) {
    throw UserError("--radius: expected a localisation radius > 0, got " + std::to_string(a.radius));
  }
  // -v: where the time goes, phase by phase (docs/performance.md compares the whole run with one
  // matrix product).
  auto phase_start = std::chrono::steady_clock::now();
  const auto phase_done = [&phase_start](const char* what) {
    spdlog::debug("match: {} {:.3f} s", what, seconds_since(phase_start));
    phase_start = std::chrono::steady_clock::now();
  };
  a.describe.precision = a.precision;  // --precision covers the image model of --image-model too
  if (!a.reference_images.empty())
    a.reference = descriptors_of_images(a.reference_images, a.reference, "--reference", a.describe, a.image_size, device);
  if (!a.query_images.empty())
    a.query = descriptors_of_images(a.query_images, a.query, "--query", a.describe, a.image_size, device);
  if (a.reference.empty() || a.query.empty())
    throw UserError(std::string(a.reference.empty() ? "--reference" : "--query") +
                    ": expected a descriptor file or --" + (a.reference.empty() ? "reference" : "query") + "-images");
  Traversal reference = load_traversal_files("reference", {a.reference, a.reference_positions, a.reference_bounds});
  Traversal query = load_traversal_files("query", {a.query, "", a.query_bounds});
  require_same_dim(reference, query, a.reference, a.query);
  phase_done("load");
  EmbeddedPair embedded = embed_pair(a, reference, query, device);
  phase_done(a.checkpoint.empty() && a.model.empty() ? "L2 normalisation" : "transform");
  const int64_t seq_len = embedded.seq_len;
  require_windows(reference, seq_len, a.reference, a.reference_bounds);
  require_windows(query, seq_len, a.query, a.query_bounds);
  const RetrieverOptions options = retriever_options(a, seq_len);
  spdlog::info("matching {} query against {} reference frames, L = {}", query.size(), reference.size(), seq_len);
  if (options.mode == RetrievalMode::kExhaustive && a.top_k <= 0) {
    const torch::Tensor distances =
        exhaustive_distances(embedded.reference, embedded.query, seq_len, options.aggregation, options.velocities);
    phase_done("sequence distances");
    // The inputs are done with: their memory goes back to the kernel for the output's page cache.
    embedded = EmbeddedPair{};
    reference.descriptors = query.descriptors = torch::Tensor();
    release_free_memory();
    write_tensor(a.out, distances.to(torch::kFloat32));
    phase_done("write");
    spdlog::info("wrote the [{}, {}] sequence distance matrix to {}", distances.size(0), distances.size(1), a.out);
    return 0;
  }
  const double radius = a.radius_given ? a.radius : embedded.model_radius.value_or(kDefaultRadius);
  if (!a.radius_given) {
    spdlog::info("match confidence at radius {}: {}", radius,
                 embedded.model_radius ? "the model's training run's data.radius.eval (--radius overrides it)"
                                       : "the default (no model that records its run's radius; --radius sets it)");
  }
  if (a.radius_given && embedded.model_radius && *embedded.model_radius != radius) {
    spdlog::warn("--radius {} is not the model's training run's data.radius.eval ({}): the confidence thresholds of "
                 "that run's metrics.json do not hold at this radius",
                 radius, *embedded.model_radius);
  }
  const std::unique_ptr<Retriever> retriever = make_retriever(options);
  const int64_t k = a.top_k > 0 ? a.top_k : 1;
  const Retrieval ranked = retriever->retrieve(embedded.reference, embedded.query, std::max(k, kConfidenceRanks));
  const nlohmann::json used = retriever->parameters_used();
  if (options.mode == RetrievalMode::kOnline) {
    spdlog::info("online: {} query frames against {} reference frames, L = {}: latency median {:.2f} ms, 95th "
                 "percentile {:.2f} ms per frame",
                 query.size(), reference.size(), seq_len, used.value("latency_ms_median", 0.0),
                 used.value("latency_ms_p95", 0.0));
  }
  spdlog::info("retrieval: {}", used.dump());
  const torch::Tensor confidence =
      match_confidence(ranked.indices, ranked.distances, reference.positions, radius).to(torch::kFloat32);
  const int64_t kept = std::min(k, ranked.indices.size(1));
  write_matrix(a.out, to_int64_matrix(ranked.indices.slice(1, 0, kept).contiguous()));
  write_matrix(suffixed_path(a.out, "_distances"), to_float_matrix(ranked.distances.slice(1, 0, kept).contiguous()));
  write_matrix(suffixed_path(a.out, "_confidence"), to_float_matrix(confidence.unsqueeze(1).contiguous()));
  spdlog::info("wrote the {} best reference frames per query frame [{}, {}] to {}, their distances to {} and the "
               "match confidence (best / best outside radius {}, lower = more certain) to {}",
               kept, ranked.indices.size(0), kept, a.out, suffixed_path(a.out, "_distances"), radius,
               suffixed_path(a.out, "_confidence"));
  return 0;
}

}  // namespace

void add_match_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<MatchArgs>();
  CLI::App* cmd = root.add_subcommand("match", "Sequence distances (or top-K matches) of a query traversal against a map");
  cmd->add_option("--reference", a->reference, "Reference descriptors [N_ref, D] (.npy or file.h5:/dataset)");
  cmd->add_option("--query", a->query, "Query descriptors [N_query, D]");
  cmd->add_option("--reference-images", a->reference_images,
                  "Instead of --reference: the map's images (a folder, a .txt list or a video), described with the "
                  "built-in patchnorm or --image-model and cached in runs/descriptor-cache");
  cmd->add_option("--query-images", a->query_images, "Instead of --query: the query's images");
  cmd->add_option("--image-model", a->describe.model, "TorchScript image model for the images (default: patchnorm)");
  cmd->add_option("--image-size", a->image_size, "Resize the images to WIDTHxHEIGHT (patchnorm default 64x32)");
  cmd->add_option("--reference-bounds", a->reference_bounds, "Optional [N_ref, 2] sequence bounds");
  cmd->add_option("--query-bounds", a->query_bounds, "Optional [N_query, 2] sequence bounds");
  cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint from train (default: raw descriptors)");
  cmd->add_option("--model", a->model, "TorchScript file from export");
  cmd->add_option("--seq-len", a->seq_len, "Sequence length L (default: the model's, else 5)")->check(CLI::PositiveNumber);
  cmd->add_option("--top-k", a->top_k,
                  "Write the K nearest reference indices [N_query, K] to --out and their distances to "
                  "<out>_distances instead of the full matrix")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--online", a->online,
                "Match query frames one at a time with trailing windows (the robot's mode); writes the --top-k "
                "(default 1) best reference frames per query frame");
  CLI::Option* shortlist = add_choice_option(
      cmd, "--shortlist", a->shortlist_index,
      "With --top-k: FAISS top-K single-frame candidates re-ranked by sequence distance, no N x M matrix "
      "(rows with fewer than K candidates end in index -1, distance inf)");
  shortlist->default_str("");  // none: exhaustive
  add_choice_option(cmd, "--aggregation", a->aggregation,
                    "How Eq. 4 sums the aligned frame distances: shifted (default, fast) or conv2d (the paper's form); "
                    "same numbers");
  cmd->add_option("--velocities", a->velocities,
                  "Reference frames per query frame tried, e.g. 1,1.5,2: each window pair's distance is the minimum "
                  "over these slopes (default 1 = Eq. 4)")
      ->delimiter(',');
  cmd->add_option("--reference-positions", a->reference_positions,
                  "Optional [N_ref, 1..3] reference positions for the match confidence (default: frame index)");
  CLI::Option* radius = cmd->add_option(
      "--radius", a->radius,
      "Localisation radius of the match confidence, in position units (default: the --checkpoint's or --model's "
      "training run's data.radius.eval, else 10)");
  cmd->add_option("--out", a->out, "Output: [N_ref, N_query] float32 .npy or file.h5:/dataset")->required();
  cmd->add_option("--device", a->device, "cpu or cuda");
  cmd->add_option("--threads", a->threads, "CPU threads (0 = every core)")->check(CLI::NonNegativeNumber);
  add_choice_option(cmd, "--precision", a->precision,
                    "Products in fp32, bf16 (bf16 operands, fp32 accumulation: ~2x faster where the CPU has "
                    "avx512_bf16 or amx_bf16; the rounded descriptors' distances, float32 through oneDNN on "
                    "AVX-512 CPUs, rounded to bf16 elsewhere) or auto (the default: bf16 where the CPU has "
                    "them, fp32 elsewhere); also --image-model's (through LibTorch's autocast)");
  cmd->callback([a, selected, shortlist, radius] {
    a->shortlist = shortlist->count() > 0;
    a->radius_given = radius->count() > 0;
    *selected = [a] { return run_match(*a); };
  });
}

}  // namespace seqmatchnet::cli
