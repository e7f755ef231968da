#include "seqmatchnet/match/shortlist.h"

#include "seqmatchnet/common/stopwatch.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <ATen/Parallel.h>
#include <faiss/utils/distances.h>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_index.h"
#include "seqmatchnet/match/velocity.h"

namespace seqmatchnet {

void ShortlistOptions::check(const std::string& p) const {
  require(k >= 1, p, "k", "K >= 1 candidates per query, got " + std::to_string(k));
  require(nlist >= 0, p, "nlist", "0 (automatic) or a number of lists >= 1, got " + std::to_string(nlist));
  require(nprobe >= 0, p, "nprobe", "0 (automatic) or a number of lists >= 1, got " +
                                        std::to_string(nprobe));
  require(m >= 2, p, "m", "at least 2 links per node, got " + std::to_string(m));
  require(ef_search >= 1, p, "ef_search", "a search breadth >= 1, got " + std::to_string(ef_search));
}

namespace {

// Query windows handled per FAISS search call: bounds the search results held at once
// (kQueryChunk * k labels and scores) while keeping FAISS's blocked products efficient; the
// chunks of a run of rows that starts at a multiple of it are the whole batch's (retrieval.h).
constexpr int64_t kQueryChunk = kQueryRowBlock;

// One slope of the re-ranking: its offsets and the window start it gives each reference frame.
struct RerankSlope {
  const int64_t* offsets;           // [L] round(v t)
  int64_t lead;                     // round(v floor(L/2))
  const int64_t* reference_starts;  // [N] first frame of each reference frame's slope window, -1 if none
};

// Everything the re-ranking of one query window reads; raw pointers into contiguous tensors.
struct RerankInputs {
  const float* reference;
  const float* query;
  std::vector<RerankSlope> slopes;  // the first is velocity [1.0]'s own when that is the only one
  const int64_t* reference_bounds;  // [N, 2]
  int64_t dim, seq_len, k, search_k;
  const int64_t* labels;  // search results of query frames [f0, f0 + chunk frames)
  int64_t f0;
};

// Candidate reference frames of the query window starting at `qs`: for each slope, each hit r of
// query frame qs + l votes for the reference frame whose window has r at offset round(v l)
// (frame r - round(v l) + lead; for v = 1, r - l + L/2), kept inside r's sequence. Frames no
// slope fits are dropped. Sorted and deduplicated in `out`.
void collect_candidates(const RerankInputs& in, int64_t qs, std::vector<int64_t>* out) {
  out->clear();
  for (const RerankSlope& slope : in.slopes) {
    for (int64_t l = 0; l < in.seq_len; ++l) {
      const int64_t* hits = in.labels + (qs + l - in.f0) * in.search_k;
      for (int64_t h = 0; h < in.search_k; ++h) {
        const int64_t r = hits[h];
        if (r < 0) continue;  // FAISS found fewer than k (ivf with few lists probed)
        const int64_t lo = in.reference_bounds[2 * r], hi = in.reference_bounds[2 * r + 1];
        const int64_t i = std::clamp(r - slope.offsets[l] + slope.lead, lo, hi - 1);
        if (slope.reference_starts[i] >= 0) out->push_back(i);
      }
    }
  }
  std::sort(out->begin(), out->end());
  out->erase(std::unique(out->begin(), out->end()), out->end());
}

// Exact sequence distance of the reference window starting at `rs` along `offsets` and query
// window `qs`: the mean of the L unit distances sqrt(2 - 2 a.b), as sequence_distance_matrix
// computes it.
float window_distance(const RerankInputs& in, const int64_t* offsets, int64_t rs, int64_t qs) {
  double sum = 0;
  for (int64_t t = 0; t < in.seq_len; ++t) {
    const float dot = faiss::fvec_inner_product(in.reference + (rs + offsets[t]) * in.dim, in.query + (qs + t) * in.dim,
                                                static_cast<size_t>(in.dim));
    sum += std::sqrt(std::max(2.0 - 2.0 * static_cast<double>(dot), 0.0));
  }
  return static_cast<float>(sum / static_cast<double>(in.seq_len));
}

// The minimum over the slopes that fit reference frame i.
float slope_distance(const RerankInputs& in, int64_t i, int64_t qs) {
  float best = std::numeric_limits<float>::infinity();
  for (const RerankSlope& slope : in.slopes) {
    const int64_t rs = slope.reference_starts[i];
    if (rs >= 0) best = std::min(best, window_distance(in, slope.offsets, rs, qs));
  }
  return best;
}

}  // namespace

Retrieval shortlist_retrieve(const torch::Tensor& reference, const torch::Tensor& query,
                             const torch::Tensor& reference_bounds, const torch::Tensor& query_bounds,
                             int64_t seq_len, const ShortlistOptions& options, ShortlistStats* stats,
                             const std::vector<double>& velocities, std::optional<QueryRows> rows) {
  options.check("eval.shortlist");
  check_velocities(velocities, "eval", "velocities");
  const torch::NoGradGuard no_grad;
  const torch::Tensor ref = reference.to(torch::kCPU, torch::kFloat32).contiguous();
  const torch::Tensor qry = query.to(torch::kCPU, torch::kFloat32).contiguous();
  const torch::Tensor ref_bounds = reference_bounds.to(torch::kCPU, torch::kInt64).contiguous();
  const std::vector<SlopeWindow> windows = slope_windows(velocities, seq_len);
  std::vector<torch::Tensor> slope_starts, slope_offsets;
  for (const SlopeWindow& w : windows) {
    slope_starts.push_back(slope_window_starts(ref_bounds, w).contiguous());
    slope_offsets.push_back(torch::tensor(w.offsets, torch::kInt64));
  }
  const torch::Tensor q_starts = window_starts(query_bounds.to(torch::kCPU, torch::kInt64), seq_len).contiguous();
  // The query frames answered, [first, first + m); output row j - first.
  const QueryRows answered = rows.value_or(QueryRows{0, qry.size(0)});
  const int64_t n = ref.size(0), m = answered.size(), first = answered.begin, k = options.k;
  const int64_t search_k = std::min(k, n);
  ShortlistStats local;
  ShortlistStats& s = stats ? *stats : local;
  s = ShortlistStats{};

  auto start = std::chrono::steady_clock::now();
  const FrameIndex index(ref, options);
  s.build_seconds = seconds_since(start);
  s.index_bytes = index.bytes();
  s.nlist = index.nlist();
  s.nprobe = index.nprobe();

  torch::Tensor indices = torch::full({m, k}, -1, torch::kInt64);
  torch::Tensor distances = torch::full({m, k}, std::numeric_limits<float>::infinity(), torch::kFloat32);
  s.output_bytes = m * k * static_cast<int64_t>(sizeof(int64_t) + sizeof(float));
  int64_t* out_index = indices.data_ptr<int64_t>();
  float* out_distance = distances.data_ptr<float>();
  const int64_t* qs_all = q_starts.data_ptr<int64_t>() + first;  // indexed by output row
  std::atomic<int64_t> candidates{0};

  RerankInputs in{ref.data_ptr<float>(), qry.data_ptr<float>(), {}, ref_bounds.data_ptr<int64_t>(),
                  ref.size(1), seq_len, k, search_k, nullptr, 0};
  for (size_t w = 0; w < windows.size(); ++w) {
    in.slopes.push_back({slope_offsets[w].data_ptr<int64_t>(), windows[w].lead, slope_starts[w].data_ptr<int64_t>()});
  }
  std::vector<int64_t> labels;
  std::vector<float> scores;
  for (int64_t j0 = 0; j0 < m; j0 += kQueryChunk) {
    const int64_t j1 = std::min(m, j0 + kQueryChunk);
    // Query frames the chunk's windows cover (a window start lies within L of its frame).
    int64_t f0 = std::numeric_limits<int64_t>::max(), f1 = -1;
    for (int64_t j = j0; j < j1; ++j) {
      if (qs_all[j] < 0) continue;
      f0 = std::min(f0, qs_all[j]);
      f1 = std::max(f1, qs_all[j] + seq_len);
    }
    if (f1 < 0) continue;  // no window in this chunk
    labels.resize(static_cast<size_t>((f1 - f0) * search_k));
    scores.resize(labels.size());
    start = std::chrono::steady_clock::now();
    index.search(qry.slice(0, f0, f1), search_k, labels.data(), scores.data());
    s.search_seconds += seconds_since(start);
    in.labels = labels.data();
    in.f0 = f0;

    start = std::chrono::steady_clock::now();
    at::parallel_for(j0, j1, 16, [&](int64_t b, int64_t e) {
      std::vector<int64_t> cand;
      std::vector<std::pair<float, int64_t>> scored;
      int64_t counted = 0;
      for (int64_t j = b; j < e; ++j) {
        const int64_t qs = qs_all[j];
        if (qs < 0) continue;
        collect_candidates(in, qs, &cand);
        scored.clear();
        for (int64_t i : cand) scored.emplace_back(slope_distance(in, i, qs), i);
        const auto kept = std::min<size_t>(static_cast<size_t>(k), scored.size());
        // (distance, index) pairs: ties, e.g. frames sharing a window at a bound, go to the
        // smaller reference index, so results do not depend on thread count or hit order.
        std::partial_sort(scored.begin(), scored.begin() + static_cast<std::ptrdiff_t>(kept), scored.end());
        for (size_t c = 0; c < kept; ++c) {
          out_distance[j * k + static_cast<int64_t>(c)] = scored[c].first;
          out_index[j * k + static_cast<int64_t>(c)] = scored[c].second;
        }
        counted += static_cast<int64_t>(cand.size());
      }
      candidates += counted;
    });
    s.rerank_seconds += seconds_since(start);
    const auto threads = static_cast<int64_t>(at::get_num_threads());
    const int64_t search_bytes = static_cast<int64_t>(labels.size() * (sizeof(int64_t) + sizeof(float)));
    const auto slopes = static_cast<int64_t>(windows.size());
    const int64_t rerank_bytes = threads * slopes * seq_len * search_k * static_cast<int64_t>(sizeof(int64_t) + 12);
    s.working_bytes = std::max(s.working_bytes, search_bytes + rerank_bytes);
  }
  s.candidates = candidates.load();
  return {indices, distances};
}

}  // namespace seqmatchnet
