#include "seqmatchnet/eval/evaluate_sequence.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/eval/evaluate_model.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/descriptor_retriever.h"
#include "seqmatchnet/match/hierarchical_retriever.h"

namespace seqmatchnet {

EmbeddedTraversal embed_traversal_windows(SequenceDescriptor model, const Traversal& traversal, int64_t seq_len,
                                     const torch::Device& device) {
  if (model->describes_frames()) return {embed_single_frames(model, traversal.descriptors, device), traversal.seq_bounds};
  return {embed_windows(model, traversal.descriptors, window_starts(traversal.seq_bounds, seq_len), seq_len, device),
          traversal.seq_bounds};
}

std::unique_ptr<Retriever> sequence_model_retriever(SequenceDescriptor model, const EvalOptions& options,
                                                    const MatchOptions& match) {
  if (model->describes_frames()) return make_retriever(eval_retriever_options(options, match));
  if (options.mode == EvalMode::kOnline) {
    throw UserError("eval.mode: expected exhaustive for model.kind " + choice_name(model->kind()) +
                    " (it describes whole windows; online matches frames with trailing windows)");
  }
  return make_descriptor_retriever({options.seq_len, options.shortlist});
}

RecallReport evaluate_sequence_model(SequenceDescriptor model, const SplitData& split, const EvalOptions& options,
                                     double radius, const torch::Device& device, const MatchOptions& match,
                                     Communicator* comm) {
  const std::unique_ptr<Retriever> retriever = sequence_model_retriever(model, options, match);
  RecallReport report =
      evaluate_retrieval(*retriever, embed_traversal_windows(model, split.reference, options.seq_len, device),
                         embed_traversal_windows(model, split.query, options.seq_len, device), split, options, radius, comm);
  report.retrieval["model_kind"] = choice_name(model->kind());
  if (model->kind() == ModelKind::kSeqNet) report.retrieval["kernel_size"] = model->kernel_size();
  return report;
}

RecallReport evaluate_hierarchical(SequenceDescriptor shortlist, const Model& frame_model, const SplitData& split,
                                   const EvalOptions& options, double radius, const torch::Device& device,
                                   const MatchOptions& match, Communicator* comm) {
  HierarchicalRetrieverOptions o;
  o.k = options.hierarchical.k;
  o.seq_len = options.seq_len;
  o.aggregation = match.aggregation;
  const std::unique_ptr<Retriever> retriever =
      make_hierarchical_retriever(embed_traversal_windows(shortlist, split.reference, options.seq_len, device),
                                  embed_traversal_windows(shortlist, split.query, options.seq_len, device), o);
  const std::string what = "eval.hierarchical: the re-ranking model";
  RecallReport report = evaluate_retrieval(*retriever, embed_for_sequence_matching(frame_model, split.reference, device, what),
                                           embed_for_sequence_matching(frame_model, split.query, device, what), split,
                                           options, radius, comm);
  report.retrieval["shortlist_model"] = choice_name(shortlist->kind());
  report.retrieval["reranking_model"] = as_sequence_descriptor(frame_model) ? std::string("seqnet S1") : model_name(frame_model);
  return report;
}

}  // namespace seqmatchnet
