#pragma once
// What `seqmatchnet match` does, as a library call: a query traversal against a map, both given
// as descriptor files (or as images, described and cached as data.*.images are), through a model
// (a transform checkpoint, a TorchScript export, or none: the raw descriptors), giving the full
// sequence distance matrix or the K best reference frames of every query frame with the best
// match's confidence.
//
//   TraversalMatchOptions o;
//   o.reference = "summer.npy"; o.query = "winter.npy"; o.checkpoint = "best.pt"; o.top_k = 5;
//   const TraversalMatch m = match_traversals(o, torch::kCPU);
//   write_traversal_match(m, "top5.npy");   // top5.npy, top5_distances.npy, top5_confidence.npy

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "seqmatchnet/data/images/describe_options.h"
#include "seqmatchnet/match/retriever.h"

namespace seqmatchnet {

struct TraversalMatchOptions {
  std::string reference, query;                 // descriptor files: [N, D] float .npy or file.h5:/dataset
  std::string reference_images, query_images;   // instead: images (a folder, a .txt list or a video)
  std::string image_size;                       // images resized to WIDTHxHEIGHT ("" = describe's default)
  DescribeOptions describe;                     // how images become descriptors (patchnorm or describe.model)
  std::string reference_bounds, query_bounds;   // optional [N, 2] int64 sequence bounds
  std::string reference_positions;              // optional [N_ref, 1..3]: the confidence's radius is in
                                                // their units (default: the frame index)
  std::string checkpoint;                       // a transform checkpoint from train, or
  std::string model;                            // a TorchScript export; neither = raw descriptors
  int64_t seq_len = 0;                          // L; 0 = the model's training L, else 5
  int64_t top_k = 0;                            // 0: the whole [N_ref, N_query] matrix (exhaustive
                                                // only); K: the K best reference frames per query frame
  RetrievalMode mode = RetrievalMode::kExhaustive;  // exhaustive | shortlist (FAISS, with top_k) | online
  ShortlistIndex shortlist_index = ShortlistIndex::kFlat;
  Aggregation aggregation = Aggregation::kShiftedDiagonal;
  std::vector<double> velocities = {1.0};
  std::optional<double> radius;                 // the confidence's; none = the model's training run's
                                                // data.radius.eval, else data.radius.eval's default

  // UserError for a combination that cannot run ("--online and --shortlist", a shortlist without
  // top_k, a checkpoint and an export both, a radius <= 0, images and descriptors of one side).
  void check() const;
};

struct TraversalMatch {
  int64_t seq_len = 5;
  int64_t reference_frames = 0, query_frames = 0;
  // top_k 0: the sequence distance matrix [N_ref, N_query] float32.
  torch::Tensor distances;
  // top_k K: indices [N_query, K] int64 (-1 where fewer qualify), their sequence distances
  // [N_query, K] float32 (ascending, +inf padding) and each query frame's confidence [N_query]
  // float32 (eval/precision_recall.h's ratio over the first kConfidenceRanks ranks).
  torch::Tensor indices, top_distances, confidence;
  double radius = 0;          // the confidence's radius
  std::string radius_source;  // where it came from, for the log
  nlohmann::json retrieval;   // what the retriever used (Retriever::parameters_used)
};

// Loads both traversals, embeds them with the model and matches them as `options` says.
// UserError for bad files, dimensions that differ, a model of another dimension or kind, and
// traversals too short for a window of L.
TraversalMatch match_traversals(const TraversalMatchOptions& options, const torch::Device& device);

// Writes `match` to `out` (the matrix; or the indices, and <out>_distances / <out>_confidence
// beside it), atomically; returns a line saying what was written where.
std::string write_traversal_match(const TraversalMatch& match, const std::string& out);

}  // namespace seqmatchnet
