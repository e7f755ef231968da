#pragma once
// The data of an experiment loaded: a reference and a query traversal, their splits and radii,
// from the embedded route simulator, from the user's files, or from the authors' data release
// (data/release/release_dataset.h); the options themselves are data/data_options.h.

#include <optional>
#include <string>
#include <vector>

#include "seqmatchnet/data/data_options.h"
#include "seqmatchnet/data/traversal.h"

namespace seqmatchnet {

// Loads (or simulates) the traversals. Throws UserError on any bad file, on descriptors whose
// dimension differs between traversals, and on splits outside the traversals. Warns about
// all-zero descriptor rows. `options` is not changed: the resolved copy is Dataset::options.
Dataset load_dataset(const DataOptions& options);

// Throws UserError("<query_file>: descriptors are <d>-D, expected <D>-D like <reference_file>") unless
// both traversals have the same descriptor dimension.
void require_same_dim(const Traversal& reference, const Traversal& query, const std::string& reference_file,
                      const std::string& query_file);

// Throws UserError unless at least one window of `seq_len` frames fits in `t`: "<what>: N frames,
// fewer than ..." when the traversal is too short, "<bounds>: the longest sequence of <what> has
// ..." when only its sequences are. `what` names the traversal (split key or file), `bounds`
// where its sequences come from.
void require_windows(const Traversal& t, int64_t seq_len, const std::string& what, const std::string& bounds);

// Loads one traversal from files (the `match` command uses this without a config). Pixels
// without descriptors are described by patchnorm with patches of `patch` pixels.
Traversal load_traversal_files(const std::string& name, const TraversalFilesOptions& files, int64_t patch = 8);

// The pixels of an [N, H, W] / [N, H, W, 3] uint8 .npy as a [N, H, W, C] tensor (UserError
// naming the file for another dtype or shape).
torch::Tensor read_pixel_tensor(const std::string& path);

// Patch-normalised descriptors [N, H * W] of pixels [N, H, W, C] (frame_features.h's
// patchnorm at the pixels' own size); UserError naming `what` when `patch` divides neither side.
torch::Tensor patchnorm_of_pixels(const torch::Tensor& pixels, int64_t patch, const std::string& what);

// One split of both traversals.
struct SplitData {
  SplitName name = SplitName::kTest;
  Traversal reference;
  Traversal query;
};

// The split `name` of `data` (its ranges from data.options.splits). Unset splits give the whole
// traversals when `whole_if_unset`, nullopt otherwise. Throws UserError when a range is outside
// its traversal or the split has no window of `min_frames` frames (a sequence of that length
// must fit).
std::optional<SplitData> select_split(const Dataset& data, SplitName name, bool whole_if_unset, int64_t min_frames);

}  // namespace seqmatchnet
