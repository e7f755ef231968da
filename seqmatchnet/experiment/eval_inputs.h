#pragma once
// What every evaluation-like command (eval, figures, a reproduce cell) works on: a model, the
// dataset and one split of it.

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/model/model.h"

namespace seqmatchnet {

struct EvalInputs {
  // On the device, in eval mode: the checkpoint's model, or for model.kind smoothing | delta
  // without a checkpoint that fixed descriptor for windows of eval.seq_len; empty = the raw
  // descriptors.
  Model model{nullptr};
  // eval.hierarchical.shortlist's model (a sequence descriptor), when hierarchical retrieval is on.
  SequenceDescriptor shortlist_model{nullptr};
  std::string shortlist_checkpoint;  // its file ("" for smoothing | delta)
  std::string model_provenance;      // the checkpoint's training provenance (CheckpointState::provenance_json)
  Dataset data;                      // data.options: the resolved data section
  SplitData split;                   // windows of eval.seq_len fit
};

// Loads the model of `checkpoint` (empty = raw descriptors) onto `device`, the dataset of
// options.data, and its split `split` (the whole traversals when the split is unset). UserError
// when the model's input dimension differs from the data's, or when the split cannot hold a
// window of eval.seq_len frames. `data_name` names the data in that message. model.kind smoothing
// or delta without a checkpoint gives that fixed descriptor (UserError with a checkpoint: they
// have no parameters); seqnet needs its checkpoint.
EvalInputs load_eval_inputs(const ExperimentOptions& options, const torch::Device& device, const std::string& checkpoint,
                            SplitName split, const std::string& data_name = "the data");

// load_eval_inputs on a dataset already loaded (suites evaluate many cells on one).
EvalInputs eval_inputs_for(const ExperimentOptions& options, const Dataset& data, const torch::Device& device,
                           const std::string& checkpoint, SplitName split, const std::string& data_name = "the data");

// Evaluates what `in` holds on in.split, as options.eval says: hierarchical retrieval when
// eval.hierarchical is on, else the model as it is matched (eval/evaluate_model.h). With `comm` (a worker of a distributed job), the
// queries are shared among its ranks and every rank returns the whole report
// (eval/shared_retrieval.h).
RecallReport evaluate_inputs(const EvalInputs& in, const ExperimentOptions& options, const torch::Device& device,
                             Communicator* comm = nullptr);

}  // namespace seqmatchnet
