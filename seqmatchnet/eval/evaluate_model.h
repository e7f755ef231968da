#pragma once
// Evaluation of any model (model/model.h) as it is matched: per-frame models (the transform,
// the image models, SeqNet S1) and the raw descriptors by sequence matching (evaluate(),
// evaluate.h), window models by their window descriptors (evaluate_sequence_model(),
// evaluate_sequence.h). What train, eval, figures and reproduce call, so none of them asks the
// model's kind.

#include <torch/torch.h>

#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/model/model.h"

namespace seqmatchnet {

// Evaluates `model` (empty = the raw descriptors) on `split` at windows of options.seq_len
// frames with localisation radius `radius`; `comm` as evaluate_retrieval's (shares of the
// queries over a distributed job's ranks).
RecallReport evaluate_model(const Model& model, const SplitData& split, const EvalOptions& options, double radius,
                            const torch::Device& device, const MatchOptions& match = {}, Communicator* comm = nullptr);

// The frames of `t` through `model` for sequence matching, on `device`: a per-frame model's
// embeddings, S1's single-frame outputs, or the raw descriptors L2-normalised for an empty model.
// UserError("<what>: ... describes whole windows ...") for a window model.
EmbeddedTraversal embed_for_sequence_matching(const Model& model, const Traversal& t, const torch::Device& device,
                                              const std::string& what);

}  // namespace seqmatchnet
