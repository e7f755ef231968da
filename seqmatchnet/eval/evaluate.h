#pragma once
// Evaluation, paper Sec. 3.3: every query frame is the centre of a query sequence of length L,
// compared with every reference sequence window; Recall@N of the nearest reference frames.

#include <array>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/eval/hierarchical_options.h"
#include "seqmatchnet/eval/recall.h"
#include "seqmatchnet/match/match_options.h"
#include "seqmatchnet/match/retriever.h"
#include "seqmatchnet/match/shortlist.h"
#include "seqmatchnet/model/transform.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

// How evaluation matches each query frame.
enum class EvalMode {
  kExhaustive,  // Sec. 3.3: every query frame the centre of its window, against every reference
                // window (or the shortlist's candidates)
  kOnline,      // as the robot does: query frames one at a time in their order, each matched at once
                // with the trailing window of the L frames up to it (match/online_localizer.h),
                // every frame counted (the first of a sequence with the frames it has)
};
constexpr std::array<Choice<EvalMode>, 2> choices(EvalMode) {
  return {{{EvalMode::kExhaustive, "exhaustive"}, {EvalMode::kOnline, "online"}}};
}

struct EvalOptions {
  EvalMode mode = EvalMode::kExhaustive;                    // exhaustive | online (see above)
  int64_t seq_len = 5;                                      // L at test time (1 = single-frame)
  std::vector<int64_t> recall_at = {1, 5, 10, 20, 100};     // N of Recall@N
  std::vector<double> radii = {1, 5, 10, 20, 40, 100, 200};  // extra localisation radii
  // Section eval.shortlist: when enabled, Recall@N is read off the shortlist's re-ranked
  // candidates instead of the full matrix (maps too large for N_ref x M_query). Its k must then
  // be >= the largest recall_at: Recall@N beyond the list would silently count only k ranks.
  ShortlistOptions shortlist;
  // Section eval.hierarchical: HVPR, a sequence-descriptor shortlist re-ranked by this model.
  HierarchicalOptions hierarchical;
  // Reference frames per query frame tried when matching (match/velocity.h): a window pair's
  // distance is the minimum over these slopes of the mean frame distance along each. [1.0] is
  // the paper's Eq. 4 (the L x L identity kernel); e.g. [0.8, 1, 1.25, 1.5, 2] tolerates a query
  // that drives up to twice as fast as the reference, or drops frames.
  std::vector<double> velocities = {1.0};
  // fp32 | bf16 | auto: the products of the distance matrices (runtime/precision.h); auto = bf16
  // where the CPU computes it natively (the default), fp32 elsewhere. metrics.json's
  // retrieval.precision says which was used.
  Precision precision = Precision::kAuto;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("mode", mode);
    v("seq_len", seq_len);
    v("recall_at", recall_at);
    v("radii", radii);
    v("velocities", velocities);
    v("precision", precision);
    v.section("shortlist", shortlist);
    v.section("hierarchical", hierarchical);
  }
  void check(const std::string& prefix) const;
};

// A traversal's frames through `model` (raw, L2-normalised descriptors when `model` is empty),
// on `device`, with its sequence bounds: what a Retriever matches.
EmbeddedTraversal embed_traversal(FrameEncoder model, const Traversal& traversal, const torch::Device& device);

// The retriever evaluation uses: online for eval.mode online, the shortlist when
// options.shortlist.enabled, else exhaustive.
RetrieverOptions eval_retriever_options(const EvalOptions& options, const MatchOptions& match);

// Recall@N and precision-recall of `retriever` matching the embedded `reference` and `query`
// traversals of `split` (evaluate() and the sequence-descriptor evaluation share it).
//
// Every evaluation takes `comm`, the distributed job this process is a worker of (null = one
// process): every rank then calls it with the same inputs, retrieves its share of the queries
// (eval/shared_retrieval.h) and returns the same report, the one a single process computes.
RecallReport evaluate_retrieval(Retriever& retriever, const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                                const SplitData& split, const EvalOptions& options, double radius,
                                Communicator* comm = nullptr);

// Evaluates `model` (or the raw descriptors when empty) on `split` with localisation radius
// `radius`, through the retriever eval_retriever_options() picks; the report's `retrieval` says
// what it used.
RecallReport evaluate(FrameEncoder model, const SplitData& split, const EvalOptions& options, double radius,
                      const torch::Device& device, const MatchOptions& match = {}, Communicator* comm = nullptr);

}  // namespace seqmatchnet
