#pragma once
// Retrieval by a sequence descriptor (Smoothing, Delta, SeqNet: model/sequence_descriptor.h):
// every frame's centred window of L frames is one vector, and a query's best reference frames
// are those whose window vectors are nearest by Euclidean distance, one product instead of
// sequence matching's L aligned frame distances.
//
//   exhaustive  the full [N_ref, M_query] matrix of descriptor distances, then its top k;
//   shortlist   (eval.shortlist.enabled) the FAISS index of the shortlist (shortlist.h) over the
//               reference descriptors, whose candidates are re-ranked by the exact distance:
//               with one vector per window that is nearest-neighbour search itself.
//
// The windows are data/windows.h's, as sequence matching's; frames whose sequence is shorter
// than L have none: they are never returned, and their query rows are index -1, distance +inf.

#include <memory>

#include "seqmatchnet/match/retriever.h"

namespace seqmatchnet {

struct DescriptorRetrieverOptions {
  int64_t seq_len = 5;          // L of the windows the descriptors summarise
  ShortlistOptions shortlist;   // enabled: FAISS instead of the exhaustive matrix
};

// reference.frames / query.frames: [N, D'] L2-normalised, row i the descriptor of frame i's
// window (embed_windows); seq_bounds as usual. parameters_used(): {"mode": "descriptor",
// "seq_len", "k", "search": "exhaustive" | the FAISS index, ...}.
std::unique_ptr<Retriever> make_descriptor_retriever(const DescriptorRetrieverOptions& options);

}  // namespace seqmatchnet
