#include "seqmatchnet/experiment/traversal_match.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "seqmatchnet/common/allocator.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/eval/precision_recall.h"
#include "seqmatchnet/experiment/image_sources.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/model/export.h"

namespace seqmatchnet {

namespace {

// FILE.npy -> FILE<suffix>.npy, e.g. FILE_distances.npy (also for .h5 and file.h5:/dataset).
std::string suffixed_path(const std::string& out, const std::string& suffix) {
  const auto colon = out.find(':');
  const std::string file = colon == std::string::npos ? out : out.substr(0, colon);
  const std::filesystem::path p(file);
  const std::string renamed = (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
  return colon == std::string::npos ? renamed : renamed + out.substr(colon);
}

// The confidence's radius without one given and without a model that records one.
constexpr double kDefaultRadius = RadiusOptions{}.eval;

// A traversal given as images: its descriptor file, described now or found in the cache.
std::string descriptors_of_images(const std::string& images, const TraversalMatchOptions& o, const torch::Device& device) {
  DescribeOptions d = o.describe;
  if (!o.image_size.empty()) d.size = parse_image_size(o.image_size, "--image-size");
  if (!d.model.empty()) d.method = DescribeMethod::kModel;
  d.check("describe");
  return cached_image_descriptors(images, d, device);
}

// Both traversals through the model (raw, L2-normalised descriptors without one).
struct EmbeddedPair {
  EmbeddedTraversal reference, query;
  int64_t seq_len = 5;                 // the model's training L, unless options.seq_len
  std::optional<double> model_radius;  // data.radius.eval of the model's training run, when recorded
};

EmbeddedPair embed_pair(const TraversalMatchOptions& o, Traversal& reference, Traversal& query,
                        const std::string& reference_file, const torch::Device& device) {
  EmbeddedPair out;
  torch::Tensor ref, qry;
  if (!o.model.empty()) {
    const TorchScriptTransform model(o.model);
    require_input_dim(o.model, model.in_dim(), reference_file, reference.dim());
    out.seq_len = model.seq_len();
    out.model_radius = config_eval_radius(model.metadata().provenance.training_config);
    ref = model.embed(reference.descriptors).to(device);
    qry = model.embed(query.descriptors).to(device);
  } else {
    SeqMatchTransform model{nullptr};
    if (!o.checkpoint.empty()) {
      const LoadedCheckpoint loaded = load_model(o.checkpoint, device);
      model = require_transform(loaded, o.checkpoint, "seqmatchnet match");
      out.seq_len = loaded.state.seq_len;
      out.model_radius = checkpoint_eval_radius(loaded.state);
      require_input_dim(o.checkpoint, model->in_dim(), reference_file, reference.dim());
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
  if (o.seq_len > 0) out.seq_len = o.seq_len;
  out.reference = {ref, reference.seq_bounds};
  out.query = {qry, query.seq_bounds};
  return out;
}

RetrieverOptions retriever_options(const TraversalMatchOptions& o, int64_t seq_len) {
  RetrieverOptions r;
  r.mode = o.mode;
  r.seq_len = seq_len;
  r.aggregation = o.aggregation;
  r.velocities = o.velocities;
  if (o.mode == RetrievalMode::kShortlist) {
    r.shortlist.enabled = true;
    r.shortlist.index = o.shortlist_index;
    r.shortlist.k = o.top_k;
  }
  return r;
}

// The confidence's radius, said in the log, and a warning when one given is not the model's.
double confidence_radius(const TraversalMatchOptions& o, const std::optional<double>& model_radius, std::string* source) {
  if (!o.radius) {
    *source = model_radius ? "the model's training run's data.radius.eval (--radius overrides it)"
                           : "the default (no model that records its run's radius; --radius sets it)";
    return model_radius.value_or(kDefaultRadius);
  }
  *source = "given";
  if (model_radius && *model_radius != *o.radius) {
    spdlog::warn("--radius {} is not the model's training run's data.radius.eval ({}): the confidence thresholds of "
                 "that run's metrics.json do not hold at this radius",
                 *o.radius, *model_radius);
  }
  return *o.radius;
}

}  // namespace

void TraversalMatchOptions::check() const {
  if (!checkpoint.empty() && !model.empty()) throw UserError("--checkpoint and --model: give one of them, not both");
  if (mode == RetrievalMode::kShortlist && top_k <= 0) {
    throw UserError("--shortlist: expected --top-k K as well (the shortlist yields top-K lists, not a matrix)");
  }
  if (radius && !(*radius > 0)) throw UserError("--radius: expected a localisation radius > 0, got " + std::to_string(*radius));
  for (const auto& [images, descriptors, option] : {std::tuple{&reference_images, &reference, "--reference"},
                                                    std::tuple{&query_images, &query, "--query"}}) {
    if (!images->empty() && !descriptors->empty()) {
      throw UserError(std::string(option) + ": give descriptors or images of the traversal, not both");
    }
    if (images->empty() && descriptors->empty()) {
      throw UserError(std::string(option) + ": expected a descriptor file or " + option + "-images");
    }
  }
  check_velocities(velocities, "", "--velocities");
}

TraversalMatch match_traversals(const TraversalMatchOptions& options, const torch::Device& device) {
  options.check();
  // -v: where the time goes, phase by phase (docs/performance.md compares the whole run with one
  // matrix product).
  auto phase_start = std::chrono::steady_clock::now();
  const auto phase_done = [&phase_start](const char* what) {
    spdlog::debug("match: {} {:.3f} s", what, seconds_since(phase_start));
    phase_start = std::chrono::steady_clock::now();
  };
  const std::string reference_file =
      options.reference_images.empty() ? options.reference : descriptors_of_images(options.reference_images, options, device);
  const std::string query_file =
      options.query_images.empty() ? options.query : descriptors_of_images(options.query_images, options, device);
  Traversal reference =
      load_traversal_files("reference", {reference_file, options.reference_positions, options.reference_bounds});
  Traversal query = load_traversal_files("query", {query_file, "", options.query_bounds});
  require_same_dim(reference, query, reference_file, query_file);
  phase_done("load");
  EmbeddedPair embedded = embed_pair(options, reference, query, reference_file, device);
  phase_done(options.checkpoint.empty() && options.model.empty() ? "L2 normalisation" : "transform");
  TraversalMatch out;
  out.seq_len = embedded.seq_len;
  out.reference_frames = reference.size();
  out.query_frames = query.size();
  require_windows(reference, out.seq_len, reference_file, options.reference_bounds);
  require_windows(query, out.seq_len, query_file, options.query_bounds);
  const RetrieverOptions r = retriever_options(options, out.seq_len);
  spdlog::info("matching {} query against {} reference frames, L = {}", query.size(), reference.size(), out.seq_len);
  if (r.mode == RetrievalMode::kExhaustive && options.top_k <= 0) {
    out.distances = exhaustive_distances(embedded.reference, embedded.query, out.seq_len, r.aggregation, r.velocities)
                        .to(torch::kFloat32);
    phase_done("sequence distances");
    return out;
  }
  out.radius = confidence_radius(options, embedded.model_radius, &out.radius_source);
  const std::unique_ptr<Retriever> retriever = make_retriever(r);
  const int64_t k = options.top_k > 0 ? options.top_k : 1;
  const Retrieval ranked = retriever->retrieve(embedded.reference, embedded.query, std::max(k, kConfidenceRanks));
  out.retrieval = retriever->parameters_used();
  if (r.mode == RetrievalMode::kOnline) {
    spdlog::info("online: {} query frames against {} reference frames, L = {}: latency median {:.2f} ms, 95th "
                 "percentile {:.2f} ms per frame",
                 query.size(), reference.size(), out.seq_len, out.retrieval.value("latency_ms_median", 0.0),
                 out.retrieval.value("latency_ms_p95", 0.0));
  }
  spdlog::info("retrieval: {}", out.retrieval.dump());
  out.confidence = match_confidence(ranked.indices, ranked.distances, reference.positions, out.radius).to(torch::kFloat32);
  const int64_t kept = std::min(k, ranked.indices.size(1));
  out.indices = ranked.indices.slice(1, 0, kept).contiguous();
  out.top_distances = ranked.distances.slice(1, 0, kept).contiguous();
  return out;
}

std::string write_traversal_match(const TraversalMatch& match, const std::string& out) {
  if (match.distances.defined()) {
    // The inputs are done with: their memory goes back to the kernel for the output's page cache.
    release_free_memory();
    write_tensor(out, match.distances);
    return fmt::format("wrote the [{}, {}] sequence distance matrix to {}", match.distances.size(0),
                       match.distances.size(1), out);
  }
  write_matrix(out, to_int64_matrix(match.indices));
  write_matrix(suffixed_path(out, "_distances"), to_float_matrix(match.top_distances));
  write_matrix(suffixed_path(out, "_confidence"), to_float_matrix(match.confidence.unsqueeze(1).contiguous()));
  return fmt::format("wrote the {} best reference frames per query frame [{}, {}] to {}, their distances to {} and the "
                     "match confidence (best / best outside radius {}, lower = more certain) to {}",
                     match.indices.size(1), match.indices.size(0), match.indices.size(1), out,
                     suffixed_path(out, "_distances"), match.radius, suffixed_path(out, "_confidence"));
}


}  // namespace seqmatchnet
