#include "seqmatchnet/experiment/eval_inputs.h"

#include <filesystem>

#include "seqmatchnet/eval/evaluate_sequence.h"
#include "seqmatchnet/experiment/image_sources.h"
#include "seqmatchnet/model/image_encoders.h"
#include "seqmatchnet/train/checkpoint.h"

namespace seqmatchnet {

FrameEncoder load_model_for(const std::string& checkpoint, const torch::Device& device, const std::string& data_name,
                            int64_t data_dim) {
  if (checkpoint.empty()) return nullptr;
  FrameEncoder model = require_frame_model(load_model(checkpoint, device), checkpoint, "this evaluation");
  if (model->input() == FrameInput::kDescriptors) require_input_dim(checkpoint, model->in_dim(), data_name, data_dim);
  return model;
}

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
  if (!loaded.sequence_model || loaded.sequence_model->describes_frames()) {
    throw UserError(key + ": " + path + " is a " + (loaded.sequence_model ? "SeqNet S1 (single frames)" : "transform") +
                    " checkpoint; the shortlist needs a sequence descriptor (a SeqNet trained with train.seq_len > 1)");
  }
  require_input_dim(path, loaded.sequence_model->in_dim(), key, dim);
  require(loaded.sequence_model->kernel_size() <= options.eval.seq_len, "eval", "seq_len",
          "at least the shortlist SeqNet's kernel_size (" + std::to_string(loaded.sequence_model->kernel_size()) + "), got " +
              std::to_string(options.eval.seq_len));
  in->shortlist_model = loaded.sequence_model;
  in->shortlist_checkpoint = path;
}

// evaluate_inputs in the product precision already set (runtime/precision.h).
RecallReport evaluate_inputs_in_scope(const EvalInputs& in, const ExperimentOptions& o, const torch::Device& device,
                                      Communicator* comm) {
  const double radius = in.data.options.radius.eval;
  if (in.shortlist_model) {
    if (in.sequence_model && !in.sequence_model->describes_frames()) {
      throw UserError("eval.hierarchical: the re-ranking model must match frames (a transform, SeqNet S1 or the raw "
                      "descriptors), not " + choice_name(in.sequence_model->kind()) + " descriptors");
    }
    return evaluate_hierarchical(in.shortlist_model, in.model, in.sequence_model, in.split, o.eval, radius, device,
                                 o.match, comm);
  }
  if (in.sequence_model) return evaluate_sequence_model(in.sequence_model, in.split, o.eval, radius, device, o.match, comm);
  return evaluate(in.model, in.split, o.eval, radius, device, o.match, comm);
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
    in.sequence_model = loaded.sequence_model;
    if (in.sequence_model && !in.sequence_model->describes_frames()) {
      require(in.sequence_model->kernel_size() <= options.eval.seq_len, "eval", "seq_len",
              "at least the SeqNet's kernel_size (" + std::to_string(in.sequence_model->kernel_size()) + ", " +
                  checkpoint + "), got " + std::to_string(options.eval.seq_len));
    }
    in.model_provenance = loaded.state.provenance_json;
  }
}

// The rest, once in->data holds the dataset: dimensions, the shortlist and fixed models, the split.
void complete_eval_inputs(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                          SplitName split, const std::string& data_name, EvalInputs* out) {
  EvalInputs& in = *out;
  const ModelKind kind = options.model.kind;
  if (in.model && in.model->input() == FrameInput::kDescriptors) {
    require_input_dim(checkpoint, in.model->in_dim(), data_name, in.data.reference.dim());
  }
  if (in.model && in.model->input() == FrameInput::kPixels) pixels_of(in.data.reference, in.model->kind_name());
  if (in.sequence_model) require_input_dim(checkpoint, in.sequence_model->in_dim(), data_name, in.data.reference.dim());
  if (options.eval.hierarchical.enabled()) load_shortlist_model(options, device, in.data.reference.dim(), &in);
  if (is_fixed_kind(kind)) {
    in.sequence_model = make_sequence_descriptor(options.model, in.data.reference.dim(), options.eval.seq_len);
    in.sequence_model->to(device);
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
