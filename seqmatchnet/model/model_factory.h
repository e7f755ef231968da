#pragma once
// Where models come from: built for an experiment's data (model.kind and its options), or
// rebuilt from the record a checkpoint keeps. The one place that maps a ModelKind to its class:
// a new kind is a class implementing ModelImpl (model/model.h) and a case in each function here.

#include <cstdint>
#include <string>

#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/model/model.h"
#include "seqmatchnet/model/model_options.h"

namespace seqmatchnet {

// The model `options` asks for, for frames like `sample`'s (its descriptors' dimension, or its
// pixels for an image model: their size fixes a cnn's flatten pooling, one of them probes a
// backbone) and windows of `seq_len` frames (the window models'), initialised as options.init
// says. UserError("<sample.name>: model.kind cnn reads pixels, and this traversal has none ...")
// when an image model meets a traversal without pixels.
Model make_model(const ModelOptions& options, const Traversal& sample, int64_t seq_len);

// The model `record` describes, for windows of `seq_len` frames, with freshly initialised
// parameters (the checkpoint then loads its own). `what` names the file in a UserError
// ("<what>: damaged: ...") for a record this seqmatchnet cannot rebuild.
Model rebuild_model(const ModelRecord& record, int64_t seq_len, const std::string& what);

// Throws UserError unless `model` can read `t`: the descriptors' dimension it was trained on
// ("<model_file>: model is for 128-D descriptors, <t.name> is 64-D") or, for an image model,
// pixels. Nothing to check for an empty model.
void require_model_reads(const Model& model, const std::string& model_file, const Traversal& t,
                         const std::string& data_name);

}  // namespace seqmatchnet
