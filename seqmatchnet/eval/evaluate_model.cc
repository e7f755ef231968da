#include "seqmatchnet/eval/evaluate_model.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/eval/evaluate_sequence.h"
#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/sequence_descriptor.h"

namespace seqmatchnet {

RecallReport evaluate_model(const Model& model, const SplitData& split, const EvalOptions& options, double radius,
                            const torch::Device& device, const MatchOptions& match, Communicator* comm) {
  // S1 is a window model matched frame by frame: evaluate_sequence_model retrieves it by
  // sequence matching and records its kind, as it always has.
  if (const SequenceDescriptor windows = as_sequence_descriptor(model)) {
    return evaluate_sequence_model(windows, split, options, radius, device, match, comm);
  }
  return evaluate(as_frame_encoder(model), split, options, radius, device, match, comm);
}

EmbeddedTraversal embed_for_sequence_matching(const Model& model, const Traversal& t, const torch::Device& device,
                                              const std::string& what) {
  if (const SequenceDescriptor windows = as_sequence_descriptor(model)) {
    if (!windows->describes_frames()) {
      throw UserError(what + ": " + choice_name(windows->kind()) +
                      " describes whole windows; sequence matching needs a model of single frames (a transform, an "
                      "image model, SeqNet S1 or the raw descriptors)");
    }
    return {embed_single_frames(windows, t.descriptors, device), t.seq_bounds};
  }
  return embed_traversal(as_frame_encoder(model), t, device);
}

}  // namespace seqmatchnet
