// seqmatchnet match --reference R --query Q [--checkpoint FILE | --model FILE.pt] [--seq-len L]
//                   [--top-k K [--shortlist flat|ivf|hnsw] | --online] [--aggregation shifted|conv2d]
//                   [--velocities 1,1.5,2] [--reference-positions FILE] [--radius R] --out FILE
//
// With --top-k or --online, <out>_confidence holds each query frame's match confidence
// (eval/precision_recall.h: best distance / best distance outside --radius of the best match,
// lower = more certain), read off the first kConfidenceRanks ranks whatever K is
// (experiment/traversal_match.h does the work). The radius
// is the model's run config's data.radius.eval when --radius is not given, so that the
// confidence is on the scale of that run's precision-recall and thresholds.

#include <optional>

#include <spdlog/spdlog.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/experiment/traversal_match.h"
#include "seqmatchnet/runtime/device.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet::cli {

namespace {

struct MatchArgs {
  TraversalMatchOptions match;
  bool online = false;
  bool shortlist = false;  // --shortlist given: top-K through the FAISS shortlist (else exhaustive)
  bool radius_given = false;
  double radius = 0;
  std::string out;
  std::string device = "cpu";
  int64_t threads = 0;
  Precision precision = Precision::kAuto;  // of the distance products (runtime/precision.h)
};

int run_match(const MatchArgs& given) {
  MatchArgs a = given;
  TraversalMatchOptions& o = a.match;
  if (a.online && a.shortlist) throw UserError("--online and --shortlist: give one of them, not both");
  o.mode = a.online ? RetrievalMode::kOnline : a.shortlist ? RetrievalMode::kShortlist : RetrievalMode::kExhaustive;
  if (a.radius_given) o.radius = a.radius;
  o.describe.precision = a.precision;  // --precision covers the image model of --image-model too
  o.check();
  const torch::Device device = resolve_device(a.device);
  configure_threads(a.threads);
  const Precision precision = resolve_precision(a.precision, device);
  const ProductPrecisionScope precision_scope(precision);
  spdlog::info("products in {} (--precision {}; this CPU's bf16 instructions: {})", precision_description(precision, device),
               choice_name(a.precision), cpu_bf16_features().flags());
  TraversalMatch match = match_traversals(o, device);
  if (!match.distances.defined() && !a.radius_given) {
    spdlog::info("match confidence at radius {}: {}", match.radius, match.radius_source);
  }
  spdlog::info("{}", write_traversal_match(match, a.out));
  return 0;
}

}  // namespace

void add_match_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<MatchArgs>();
  CLI::App* cmd = root.add_subcommand("match", "Sequence distances (or top-K matches) of a query traversal against a map");
  cmd->add_option("--reference", a->match.reference, "Reference descriptors [N_ref, D] (.npy or file.h5:/dataset)");
  cmd->add_option("--query", a->match.query, "Query descriptors [N_query, D]");
  cmd->add_option("--reference-images", a->match.reference_images,
                  "Instead of --reference: the map's images (a folder, a .txt list or a video), described with the "
                  "built-in patchnorm or --image-model and cached in runs/descriptor-cache");
  cmd->add_option("--query-images", a->match.query_images, "Instead of --query: the query's images");
  cmd->add_option("--image-model", a->match.describe.model, "TorchScript image model for the images (default: patchnorm)");
  cmd->add_option("--image-size", a->match.image_size, "Resize the images to WIDTHxHEIGHT (patchnorm default 64x32)");
  cmd->add_option("--reference-bounds", a->match.reference_bounds, "Optional [N_ref, 2] sequence bounds");
  cmd->add_option("--query-bounds", a->match.query_bounds, "Optional [N_query, 2] sequence bounds");
  cmd->add_option("--checkpoint", a->match.checkpoint, "Checkpoint from train (default: raw descriptors)");
  cmd->add_option("--model", a->match.model, "TorchScript file from export");
  cmd->add_option("--seq-len", a->match.seq_len, "Sequence length L (default: the model's, else 5)")->check(CLI::PositiveNumber);
  cmd->add_option("--top-k", a->match.top_k,
                  "Write the K nearest reference indices [N_query, K] to --out and their distances to "
                  "<out>_distances instead of the full matrix")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--online", a->online,
                "Match query frames one at a time with trailing windows (the robot's mode); writes the --top-k "
                "(default 1) best reference frames per query frame");
  CLI::Option* shortlist = add_choice_option(
      cmd, "--shortlist", a->match.shortlist_index,
      "With --top-k: FAISS top-K single-frame candidates re-ranked by sequence distance, no N x M matrix "
      "(rows with fewer than K candidates end in index -1, distance inf)");
  shortlist->default_str("");  // none: exhaustive
  add_choice_option(cmd, "--aggregation", a->match.aggregation,
                    "How Eq. 4 sums the aligned frame distances: shifted (default, fast) or conv2d (the paper's form); "
                    "same numbers");
  cmd->add_option("--velocities", a->match.velocities,
                  "Reference frames per query frame tried, e.g. 1,1.5,2: each window pair's distance is the minimum "
                  "over these slopes (default 1 = Eq. 4)")
      ->delimiter(',');
  cmd->add_option("--reference-positions", a->match.reference_positions,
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
