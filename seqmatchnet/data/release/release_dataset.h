#pragma once
// data.source: seqnet-release: the traversals, splits and radii of a dataset of the authors'
// data release (SeqNet / SeqMatchNet), read from ROOT/descData/ and ROOT/structFiles/.

#include "seqmatchnet/data/data_options.h"

namespace seqmatchnet {

// Loads the reference and query descriptors of `options.seqnet_release` and returns them with
// the resolved options (Dataset::options), `options` with
//   splits  set to the release's train / val / test frames (several ranges where a split has
//                   gaps, like Oxford's);
//   radius  set to train_positive = sqrt(nonTrivPosDistSqThr), train_negative = posDistThr of
//                   the train struct; eval = seqnet_release.eval_radius, or the paper's when 0.
// A split or radius the config set to something else is replaced, with a warning.
// Positions of frames that no split covers are NaN (the release gives none; no split uses them).
// Throws UserError for a missing descriptor file ("<file>: file not found (the authors publish
// the NetVLAD descriptors at <url>; put them under <root>/descData/<descriptors>/)") and for a
// descriptor file whose row count differs from its names file.
Dataset load_release_dataset(const DataOptions& options);

// Throws the missing-descriptor-file error above unless both descriptor files of
// `options` exist (a quick check before long batches; reads nothing).
void require_release_descriptor_files(const ReleaseOptions& options);

}  // namespace seqmatchnet
