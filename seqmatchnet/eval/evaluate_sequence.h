#pragma once
// Evaluation of the sequence-descriptor models (Smoothing, Delta, SeqNet S_L and S1;
// model/sequence_descriptor.h), beside evaluate() of the transform: the same splits, radii,
// Recall@N and precision-recall, through the retriever each kind needs.

#include <torch/torch.h>

#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/model/sequence_descriptor.h"

namespace seqmatchnet {

// What `model` gives of a traversal for retrieval at windows of `seq_len` frames: one
// descriptor per frame's window, or for S1 (describes_frames()) its single-frame outputs.
EmbeddedTraversal embed_traversal_windows(SequenceDescriptor model, const Traversal& traversal, int64_t seq_len,
                                     const torch::Device& device);

// The retriever for `model`: S1 is matched by sequence matching like the transform
// (eval_retriever_options), every other kind by its window descriptors (descriptor_retriever.h,
// FAISS when eval.shortlist.enabled).
std::unique_ptr<Retriever> sequence_model_retriever(SequenceDescriptor model, const EvalOptions& options,
                                                    const MatchOptions& match);

// Evaluates `model` on `split` at windows of eval.seq_len frames; the report's retrieval says
// how ("mode": "descriptor" with the model's kind, or the sequence-matching retriever for S1).
// `comm`: evaluate_retrieval's (shares of the queries over a distributed job's ranks).
RecallReport evaluate_sequence_model(SequenceDescriptor model, const SplitData& split, const EvalOptions& options,
                                     double radius, const torch::Device& device, const MatchOptions& match = {},
                                     Communicator* comm = nullptr);

// Hierarchical retrieval (HVPR): the top eval.hierarchical.k windows by `shortlist` (a
// sequence-descriptor model) re-ranked by sequence matching at eval.seq_len of `frame_model`
// (a per-frame model, SeqNet S1, or the raw descriptors when empty).
RecallReport evaluate_hierarchical(SequenceDescriptor shortlist, const Model& frame_model, const SplitData& split,
                                   const EvalOptions& options, double radius, const torch::Device& device,
                                   const MatchOptions& match = {}, Communicator* comm = nullptr);

}  // namespace seqmatchnet
