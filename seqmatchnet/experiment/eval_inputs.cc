#include "seqmatchnet/experiment/eval_inputs.h"

#include "seqmatchnet/train/checkpoint.h"

namespace seqmatchnet {

SeqMatchTransform load_model_for(const std::string& checkpoint, const torch::Device& device, const std::string& data_name,
                                 int64_t data_dim) {
  if (checkpoint.empty()) return nullptr;
  SeqMatchTransform model = load_model(checkpoint, device).model;
  require_input_dim(checkpoint, model->in_dim(), data_name, data_dim);
  return model;
}

EvalInputs load_eval_inputs(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                            SplitName split, const std::string& data_name) {
  EvalInputs in;
  // The model first: a bad checkpoint should fail before minutes of loading data.
  if (!checkpoint.empty()) {
    const LoadedCheckpoint loaded = load_model(checkpoint, device);
    in.model = loaded.model;
    in.model_provenance = loaded.state.provenance_json;
  }
  in.data = load_dataset(options.data);
  if (in.model) require_input_dim(checkpoint, in.model->in_dim(), data_name, in.data.reference.dim());
  in.split = *select_split(in.data, split, /*whole_if_unset=*/true, options.eval.seq_len);
  return in;
}

}  // namespace seqmatchnet
