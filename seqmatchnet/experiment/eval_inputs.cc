#include "seqmatchnet/experiment/eval_inputs.h"

#include <filesystem>

#include "seqmatchnet/eval/evaluate_model.h"
#include "seqmatchnet/eval/evaluate_sequence.h"
#include "seqmatchnet/experiment/image_sources.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/model/image_encoders.h"
#include "seqmatchnet/model/model_factory.h"

namespace seqmatchnet {

namespace {

// eval.hierarchical.shortlist: smoothing | delta, or a SeqNet checkpoint (a run folder: its best.pt).
void load_shortlist_model(const ExperimentOptions& options, const torch::Device& device, int64_t dim, EvalInputs* in) {
  const std::string key = "eval.hierarchical.shortlist";
  const std::string& what = options.eval.hierarchical.shortlist;
  if (const std::optional<ModelKind> kind = parse_choice<ModelKind>(what); kind && is_fixed_kind(*kind)) {
    in->shortlist_model = SequenceDescriptor(*kind, dim, 0, 1, options.eval.seq_len);
    in->shortlist_model->to(device);
    return;
  }
  std::string path = what;
  if (std::filesystem::is_directory(path)) path = (std::filesystem::path(path) / "checkpoints" / "best.pt").string();
  if (!std::filesystem::is_regular_file(path)) {
    throw UserError(key + ": expected smoothing, delta, a SeqNet checkpoint or a train run folder, got '" + what + "'");
  }
  const LoadedCheckpoint loaded = load_model(path, device);
  const SequenceDescriptor shortlist = loaded.sequence_descriptor();
  if (!shortlist || shortlist->describes_frames()) {
    throw UserError(key + ": " + path + " is a " + (shortlist ? "SeqNet S1 (single frames)" : choice_name(loaded.record.kind)) +
                    " checkpoint; the shortlist needs a sequence descriptor (a SeqNet trained with train.seq_len > 1)");
  }
  require_input_dim(path, shortlist->in_dim(), key, dim);
  require(shortlist->kernel_size() <= options.eval.seq_len, "eval", "seq_len",
          "at least the shortlist SeqNet's kernel_size (" + std::to_string(shortlist->kernel_size()) + "), got " +
              std::to_string(options.eval.seq_len));
  in->shortlist_model = shortlist;
  in->shortlist_checkpoint = path;
}

// evaluate_inputs in the product precision already set (runtime/precision.h).
RecallReport evaluate_inputs_in_scope(const EvalInputs& in, const ExperimentOptions& o, const torch::Device& device,
                                      Communicator* comm) {
  const double radius = in.data.options.radius.eval;
  if (in.shortlist_model) {
    if (in.model && in.model->matching() != Matching::kSequenceMatching) {
      throw UserError("eval.hierarchical: the re-ranking model must match frames (a transform, SeqNet S1 or the raw "
                      "descriptors), not " + choice_name(in.model->kind()) + " descriptors");
    }
    return evaluate_hierarchical(in.shortlist_model, in.model, in.split, o.eval, radius, device, o.match, comm);
  }
  return evaluate_model(in.model, in.split, o.eval, radius, device, o.match, comm);
}

}  // namespace

RecallReport evaluate_inputs(const EvalInputs& in, const ExperimentOptions& o, const torch::Device& device,
                             Communicator* comm) {
  const Precision precision = resolve_precision(o.eval.precision, device);
  const ProductPrecisionScope scope(precision);
  RecallReport report = evaluate_inputs_in_scope(in, o, device, comm);
  report.retrieval["precision"] = choice_name(precision);
  return report;
}

namespace {

// The checkpoint's model (none for the raw descriptors and the fixed kinds), checked against
// model.kind and eval.seq_len.
void load_checkpoint_model(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                           EvalInputs* out) {
  EvalInputs& in = *out;
  const ModelKind kind = options.model.kind;
  if (is_fixed_kind(kind) && !checkpoint.empty()) {
    throw UserError("model.kind: " + choice_name(kind) + " has no parameters to load from " + checkpoint +
                    " (drop --checkpoint, or set model.kind to the checkpoint's)");
  }
  if (kind == ModelKind::kSeqNet && checkpoint.empty()) {
    throw UserError("model.kind: seqnet is learnt: evaluate a trained one with --checkpoint (the raw descriptors are "
                    "model.kind transform without one)");
  }
  if (!checkpoint.empty()) {
    const LoadedCheckpoint loaded = load_model(checkpoint, device);
    in.model = loaded.model;
    if (loaded.model->matching() == Matching::kWindowDescriptors) {
      require(loaded.record.kernel_size <= options.eval.seq_len, "eval", "seq_len",
              "at least the SeqNet's kernel_size (" + std::to_string(loaded.record.kernel_size) + ", " + checkpoint +
                  "), got " + std::to_string(options.eval.seq_len));
    }
    in.model_provenance = loaded.state.provenance_json;
  }
}

// The rest, once in->data holds the dataset: dimensions, the shortlist and fixed models, the split.
void complete_eval_inputs(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                          SplitName split, const std::string& data_name, EvalInputs* out) {
  EvalInputs& in = *out;
  const ModelKind kind = options.model.kind;
  require_model_reads(in.model, checkpoint, in.data.reference, data_name);
  if (options.eval.hierarchical.enabled()) load_shortlist_model(options, device, in.data.reference.dim(), &in);
  if (is_fixed_kind(kind)) {
    in.model = make_model(options.model, in.data.reference, options.eval.seq_len);
    in.model->to(device);
  }
  in.split = *select_split(in.data, split, /*whole_if_unset=*/true, options.eval.seq_len);
}

}  // namespace

EvalInputs load_eval_inputs(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                            SplitName split, const std::string& data_name) {
  EvalInputs in;
  // The model first: a bad checkpoint should fail before minutes of loading data.
  load_checkpoint_model(options, device, checkpoint, &in);
  // Pixels for an image model: the checkpoint's kind decides (eval of a cnn run with its config
  // has model.kind cnn too; a transform's config does not need them).
  const int64_t channels = pixel_channels_of(in.model);
  in.data = load_experiment_dataset(options.data, device, channels);
  complete_eval_inputs(options, device, checkpoint, split, data_name, &in);
  return in;
}

EvalInputs eval_inputs_for(const ExperimentOptions& options, const Dataset& data, const torch::Device& device,
                           const std::string& checkpoint, SplitName split, const std::string& data_name) {
  EvalInputs in;
  load_checkpoint_model(options, device, checkpoint, &in);
  in.data = data;
  complete_eval_inputs(options, device, checkpoint, split, data_name, &in);
  return in;
}

}  // namespace seqmatchnet
