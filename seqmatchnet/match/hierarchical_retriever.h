#pragma once
// Hierarchical retrieval (HVPR, after the SeqNet paper): a sequence-descriptor model (SeqNet
// S5, Smoothing, ...) shortlists the top `k` reference windows of each query by descriptor
// distance (descriptor_retriever.h), and only those are re-ranked by sequence matching of frame
// embeddings (the transform, S1, or the raw descriptors): Eq. 4 over the same centred windows.
//
// The returned ranking: ranks 1..k are the shortlist re-ranked by exact sequence distance;
// ranks beyond k (when more are asked for) keep the shortlist model's order, with distance +inf
// (they were never matched). With k >= N_ref every reference window is re-ranked, so the result
// is the re-ranking model's own exhaustive ranking.
//
// Cost: the re-ranking reads only the candidates' order-aligned frame pairs (M k L D
// multiply-adds, against N M D for the full sequence matrix), so after the shortlist it is
// nearly free; with aggregation kConv2d it goes through the full columns instead (the paper's
// convolution, for those who ask for it), the same numbers to float rounding.

#include <memory>

#include "seqmatchnet/match/retriever.h"

namespace seqmatchnet {

struct HierarchicalRetrieverOptions {
  int64_t k = 20;                                           // windows shortlisted per query
  int64_t seq_len = 5;                                      // L of both stages' windows
  Aggregation aggregation = Aggregation::kShiftedDiagonal;  // how the re-ranking sums Eq. 4
};

// shortlist_reference / shortlist_query: the shortlist model's window descriptors of the same
// traversals retrieve() is then given the frame embeddings of (same frames, same bounds).
// parameters_used(): {"mode": "hierarchical", "seq_len", "k" (asked), "shortlist_k", "aggregation"}.
std::unique_ptr<Retriever> make_hierarchical_retriever(EmbeddedTraversal shortlist_reference,
                                                       EmbeddedTraversal shortlist_query,
                                                       const HierarchicalRetrieverOptions& options);

}  // namespace seqmatchnet
