#pragma once
// One interface over the ways of finding each query's best reference frames by sequence
// matching:
//
//   exhaustive  the full [N_ref, M_query] Eq. 4 matrix (centred windows), then its top K;
//   shortlist   FAISS top-k single-frame candidates re-ranked by exact sequence distance,
//               never an N x M matrix (shortlist.h);
//   online      query frames one at a time with trailing windows, as on the robot
//               (online_localizer.h).
//
// Like FAISS's Index::search, one call answers a batch of queries:
//
//   std::unique_ptr<Retriever> r = make_retriever(options);
//   Retrieval top = r->retrieve(reference, query, k);   // indices, distances: [M, k]
//   nlohmann::json used = r->parameters_used();          // what was actually used
//
// A worker of a distributed evaluation answers only its share of the query frames, with the
// numbers the whole batch would give them (retrieve_rows; eval/shared_retrieval.h): every mode's
// answer for a query frame depends on that frame's window alone (and, online, on the frames
// before it in its sequence), never on the other queries.
//
// Rows are padded with index -1 and distance +inf where fewer than k reference frames qualify
// (the shortlist found fewer candidates, or the query frame has no window).

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/match/retrieval.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/match/shortlist.h"

namespace seqmatchnet {

enum class RetrievalMode { kExhaustive, kShortlist, kOnline };
constexpr std::array<Choice<RetrievalMode>, 3> choices(RetrievalMode) {
  return {{{RetrievalMode::kExhaustive, "exhaustive"}, {RetrievalMode::kShortlist, "shortlist"},
           {RetrievalMode::kOnline, "online"}}};
}

struct RetrieverOptions {
  RetrievalMode mode = RetrievalMode::kExhaustive;
  int64_t seq_len = 5;                                      // L, frames per sequence
  Aggregation aggregation = Aggregation::kShiftedDiagonal;  // exhaustive: how Eq. 4 is summed
  ShortlistOptions shortlist;                               // shortlist: index and its parameters
  // Reference frames per query frame tried by every mode (velocity.h): a window pair's distance
  // is the minimum over these slopes. [1.0] = Eq. 4, the paper's diagonal.
  std::vector<double> velocities = {1.0};
};

// Embedded frames of one traversal: what a retriever matches.
struct EmbeddedTraversal {
  torch::Tensor frames;      // [N, D'] float, L2-normalised rows (through the model)
  torch::Tensor seq_bounds;  // [N, 2] int64 [start, end) of the sequence holding each frame
};

class Retriever {
 public:
  virtual ~Retriever() = default;

  // The k best reference frames of every query frame, best first: indices [M, k] int64,
  // distances [M, k] float ascending; k is clipped to N_ref. Query frames are the centres of
  // their windows (exhaustive, shortlist) or their newest frames (online).
  Retrieval retrieve(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k) {
    return retrieve_rows(reference, query, k, {0, query.frames.size(0)});
  }

  // Rows [rows.begin, rows.end) of retrieve(reference, query, k) ([rows.size(), k]), computed for
  // those query frames alone. Bit for bit the whole batch's rows when rows.begin is a multiple of
  // kQueryRowBlock (retrieval.h: the products are then the same); otherwise up to float rounding
  // (tests/eval/shared_retrieval_test.cc).
  virtual Retrieval retrieve_rows(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t k,
                                  QueryRows rows) = 0;

  // What the last retrieve() or retrieve_rows() used, for logs and metrics.json: {"mode",
  // "seq_len", "velocities", ...} plus the mode's own resolved parameters (aggregation; index,
  // nlist, nprobe, candidates per query of those rows; latency).
  virtual nlohmann::json parameters_used() const = 0;
};

// The retriever `options.mode` names. UserError when the shortlist options or the velocities
// are invalid (named eval.shortlist / eval.velocities, the keys they come from).
std::unique_ptr<Retriever> make_retriever(const RetrieverOptions& options);

// The exhaustive sequence distance matrix [N_ref, M_query] (for `match` without --top-k and for
// figures): Eq. 4 with centred windows shifted inward at bounds, +inf where a frame has no window;
// with other velocities than [1.0], the minimum over their slopes (velocity_distance_matrix).
// `rows`, when given, keeps only the columns of those query frames ([N_ref, rows.size()]).
torch::Tensor exhaustive_distances(const EmbeddedTraversal& reference, const EmbeddedTraversal& query, int64_t seq_len,
                                   Aggregation aggregation, const std::vector<double>& velocities = {1.0},
                                   std::optional<QueryRows> rows = std::nullopt);

}  // namespace seqmatchnet
