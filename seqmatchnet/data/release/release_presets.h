#pragma once
// The datasets of the authors' data release (SeqNet / SeqMatchNet): which files make up each
// one, as the authors' get_datasets.py maps them, and how it is evaluated. No file is read here.

#include <string>
#include <vector>

namespace seqmatchnet {

// How a preset's train / val / test frames are chosen.
enum class ReleaseSplitKind {
  kNamedFrames,  // each split is the frames its struct file names (Nordland: index ranges; Oxford: several ranges)
  kWholeCity,    // MSLS: one struct per city naming every frame; train = val = test = all frames
};

// Files of one traversal, relative to the release layout.
struct ReleaseTraversalNames {
  std::string descriptors;  // file in ROOT/descData/<descriptors>/
  std::string names;        // file in ROOT/structFiles/imageNamesFiles/
  std::string seq_bounds;   // file in ROOT/structFiles/seqBoundsFiles/; "" = one continuous sequence
};

struct ReleasePreset {
  std::string name;  // data.seqnet_release.dataset: nordland-sw, oxford-v1.0, msls-amman, ...
  ReleaseTraversalNames reference;
  ReleaseTraversalNames query;
  std::string train_struct;  // files in ROOT/structFiles/
  std::string val_struct;    // the release's val; Oxford's is its test struct
  std::string test_struct;
  ReleaseSplitKind split_kind = ReleaseSplitKind::kNamedFrames;
  double paper_eval_radius = 0;  // the localisation radius the papers report at
  std::string units;             // "frames" | "metres"
  std::string descriptor_url;    // where the authors publish the descriptor files
};

// Every preset, in a fixed order.
const std::vector<ReleasePreset>& release_presets();

// The preset called `name`; UserError("<key>: unknown release dataset 'x', expected one of
// nordland-sw, ...") otherwise. `key` names where the name came from.
const ReleasePreset& find_release_preset(const std::string& name, const std::string& key = "data.seqnet_release.dataset");

// Full paths of one traversal's files under `root`.
struct ReleaseTraversalPaths {
  std::string descriptors;
  std::string names;
  std::string seq_bounds;  // "" = none
};
ReleaseTraversalPaths release_traversal_paths(const std::string& root, const ReleasePreset& preset,
                                              const std::string& descriptors_subfolder, bool query);

}  // namespace seqmatchnet
