#pragma once
// What every evaluation-like command (eval, figures, a reproduce cell) works on: a model, the
// dataset and one split of it.

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

struct EvalInputs {
  SeqMatchTransform model{nullptr};  // on the device, in eval mode; empty = raw descriptors
  std::string model_provenance;      // the checkpoint's training provenance (CheckpointState::provenance_json)
  Dataset data;                      // data.options: the resolved data section
  SplitData split;                   // windows of eval.seq_len fit
};

// Loads the model of `checkpoint` (empty = raw descriptors) onto `device`, the dataset of
// options.data, and its split `split` (the whole traversals when the split is unset). UserError
// when the model's input dimension differs from the data's, or when the split cannot hold a
// window of eval.seq_len frames. `data_name` names the data in that message.
EvalInputs load_eval_inputs(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                            SplitName split, const std::string& data_name = "the data");

// The model of `checkpoint` on `device` for data of dimension `data_dim` (empty when
// `checkpoint` is empty): load_model plus the dimension check.
SeqMatchTransform load_model_for(const std::string& checkpoint, const torch::Device& device, const std::string& data_name,
                                 int64_t data_dim);

}  // namespace seqmatchnet
