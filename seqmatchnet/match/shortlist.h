#pragma once
// Shortlist mode: sequence matching for maps too large for an N_ref x M_query matrix.
//
// Exhaustive evaluation (sequence_distance.h) scores every reference window against every query
// window. At a million reference frames that matrix no longer fits, so the shortlist scores only
// a few candidates per query window:
//
//  1. A FAISS inner-product index over the single-frame reference descriptors (flat, IVF or
//     HNSW) gives the k nearest reference frames of every query frame. On unit vectors the
//     largest inner product is the smallest Euclidean distance sqrt(2 - 2 a.b).
//  2. Query window j has frames s_j + l, l = 0..L-1. A hit r of frame s_j + l votes for the
//     reference window that has r at the same offset l, i.e. starts at r - l: the window of
//     reference frame r - l + L/2, clamped into r's sequence (so near a bound it is the nearest
//     window that fits, as in sequence_distance_matrix). Votes are deduplicated: at most L * k
//     candidate reference frames per query window.
//  3. Each candidate is re-ranked by its exact sequence distance (L dot products), and the k
//     nearest are kept, ties broken by the smaller reference index.
//
// With several velocities (velocity.h), step 2 votes once per slope (the hit r of query offset l
// votes for the reference frame whose slope window has r at offset round(v l)), and step 3's
// distance is the minimum over the slopes that fit: at most n_v L k candidates, n_v L dot
// products each.
//
// Memory is the index (the reference descriptors, plus the graph for HNSW), one chunk of search
// results and the [M, k] output: O(N D + M k), never an N x M matrix. With k >= N every reference
// frame is a candidate and the result equals exhaustive top-k.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/match/retrieval.h"

namespace seqmatchnet {

// The FAISS index over single-frame reference descriptors.
enum class ShortlistIndex {
  kFlat,  // exact inner-product search
  kIvf,   // inverted lists (k-means cells), nprobe of nlist searched
  kHnsw,  // a navigable small-world graph
};
constexpr std::array<Choice<ShortlistIndex>, 3> choices(ShortlistIndex) {
  return {{{ShortlistIndex::kFlat, "flat"}, {ShortlistIndex::kIvf, "ivf"}, {ShortlistIndex::kHnsw, "hnsw"}}};
}

// YAML section eval.shortlist.
struct ShortlistOptions {
  bool enabled = false;        // off: evaluation uses the exhaustive matrix
  ShortlistIndex index = ShortlistIndex::kFlat;  // flat (exact) | ivf (inverted lists) | hnsw (graph)

  // Nearest reference frames per query frame, and the length of each query's re-ranked list.
  // 100 = the largest default Recall@N, so every default Recall@N is read off genuine ranks, and
  // L * 100 candidate windows leave room for the true match when single frames alias (see
  // tests/match/shortlist_test.cc: within 0.01 Recall@1 of exhaustive on the simulated route).
  int64_t k = 100;

  // ivf: number of inverted lists; 0 = 4 sqrt(N), at most N / 39 (FAISS wants >= 39 training
  // points per list) and at least 1.
  int64_t nlist = 0;
  // ivf: lists searched per query frame; 0 = max(32, nlist / 4), at most nlist. Queries taken
  // under another condition than the map sit far from their places' cells, so few probes miss
  // true matches: on the simulated route (raw descriptors) 19 of 76 lists lose 0.013 Recall@1 at
  // N = 3000 and 32 lose 0.002; at N = 50 000, 64 of 894 lose 0.03 and 256 lose 0.001; at
  // N = 200 000, 32 of 1789 lose 0.09. A quarter (never fewer than 32) keeps the loss near 0.002
  // and still scans 4x less than flat; set it lower only after measuring on your data.
  int64_t nprobe = 0;

  // hnsw: graph links per node (FAISS's M); memory 2 * m * 4 bytes per frame on top of the
  // descriptors.
  int64_t m = 32;
  // hnsw: breadth of the search (FAISS's efSearch); FAISS searches max(ef_search, k) wide.
  int64_t ef_search = 128;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("enabled", enabled);
    v("index", index);
    v("k", k);
    v("nlist", nlist);
    v("nprobe", nprobe);
    v("m", m);
    v("ef_search", ef_search);
  }
  // Throws UserError("<prefix>.<key>: expected ...") for the first bad value.
  void check(const std::string& prefix) const;
};

// What a shortlist run used, for logs and the benchmark.
struct ShortlistStats {
  int64_t index_bytes = 0;      // the FAISS index (vectors, lists or graph)
  int64_t working_bytes = 0;    // largest chunk of search results and candidates held at once
  int64_t output_bytes = 0;     // the [M, k] indices and distances
  int64_t candidates = 0;       // distinct candidate windows re-ranked, summed over queries
  int64_t nlist = 0;            // ivf: inverted lists built (the resolved options.nlist)
  int64_t nprobe = 0;           // ivf: lists searched per query frame (the resolved options.nprobe)
  double build_seconds = 0;     // index construction (training included)
  double search_seconds = 0;    // FAISS search of all query frames
  double rerank_seconds = 0;    // candidate generation and exact sequence distances
};

// reference: [N, D], query: [M, D] float32 on the CPU, L2-normalised rows (already transformed).
// reference_bounds: [N, 2], query_bounds: [M, 2] int64 [start, end) per frame (data/windows.h).
// Returns per query frame its window's k nearest reference frames by exact sequence distance,
// shaped like retrieve_top_k: indices [M, k] int64 (nearest first), distances [M, k] float
// (ascending). Rows with fewer than k candidates, and query frames without a window, are padded
// with index -1 and distance +inf. Reference frames without a window are never returned.
// Calls options.check("eval.shortlist") first; `stats`, when given, receives sizes and timings.
// velocities: reference frames per query frame (velocity.h); [1.0] = Eq. 4. `rows`, when given,
// answers only those query frames ([rows.size(), k]; their windows may read any query frame):
// a worker's share of a distributed evaluation. Every query's list depends on its own window's
// search results alone, so a share's rows are those of the whole batch.
Retrieval shortlist_retrieve(const torch::Tensor& reference, const torch::Tensor& query,
                             const torch::Tensor& reference_bounds, const torch::Tensor& query_bounds,
                             int64_t seq_len, const ShortlistOptions& options, ShortlistStats* stats = nullptr,
                             const std::vector<double>& velocities = {1.0},
                             std::optional<QueryRows> rows = std::nullopt);

}  // namespace seqmatchnet
