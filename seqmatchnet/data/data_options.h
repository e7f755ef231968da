#pragma once
// The `data` section of an experiment (where the traversals come from, their splits and radii)
// and what loading it gives, Dataset: types only, so that the loaders of each source
// (data/dataset.h, data/release/release_dataset.h) sit above them.

#include <array>
#include <string>
#include <vector>

#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/data/images/describe_options.h"
#include "seqmatchnet/data/simulator/simulator.h"
#include "seqmatchnet/data/traversal.h"

namespace seqmatchnet {

// Where an experiment's traversals come from (data.source).
enum class DataSource {
  kSynthetic,      // the embedded route simulator (data.synthetic)
  kFiles,          // the user's descriptor and position files (data.reference, data.query)
  kSeqnetRelease,  // the authors' data release (data.seqnet_release)
};
constexpr std::array<Choice<DataSource>, 3> choices(DataSource) {
  return {{{DataSource::kSynthetic, "synthetic"}, {DataSource::kFiles, "files"}, {DataSource::kSeqnetRelease, "seqnet-release"}}};
}

// The splits of an experiment (data.splits.<name>, `--split`).
enum class SplitName { kTrain, kVal, kTest };
constexpr std::array<Choice<SplitName>, 3> choices(SplitName) {
  return {{{SplitName::kTrain, "train"}, {SplitName::kVal, "val"}, {SplitName::kTest, "test"}}};
}

// Files of one traversal (data.reference / data.query).
struct TraversalFilesOptions {
  std::string descriptors;  // [N, D] float: "file.npy" or "file.h5:/dataset"
  std::string positions;    // [N, 1..3]: .npy, .csv, .txt or HDF5 (frame index or UTM metres)
  std::string seq_bounds;   // optional [N, 2] [start, end) per frame; empty = one continuous sequence
  // Instead of descriptors: the traversal's images (a folder, a .txt list or a video), described
  // by data.describe and cached (experiment/image_sources.h). Row i of positions is frame i kept.
  // With images, `descriptors` is ignored on input and set to the cached file when loading (so a
  // run's config.yaml names both).
  std::string images;
  // The frames as pixels, for image models (model.kind cnn, image_model): a uint8 .npy
  // [N, H, W] (grey) or [N, H, W, 3] (RGB). Without `descriptors`, the raw descriptors (the
  // baselines, mining's start) are the pixels' patch-normalised thumbnails (data.describe.patch).
  // With `images` and an image model, set when loading to the decoded frames' cache file.
  std::string pixels;
  // (Last, so that the brace-initialised {descriptors, positions, ...} of callers keep their
  // meaning.) A traversal folder (`seqmatchnet dataset images` or `bag`): its images.txt, positions.npy and
  // seq_bounds.npy stand for images, positions and seq_bounds (which are then not given), the
  // images described by data.describe (experiment/image_sources.h).
  std::string traversal;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("traversal", traversal);
    v("descriptors", descriptors);
    v("positions", positions);
    v("seq_bounds", seq_bounds);
    v("images", images);
    v("pixels", pixels);
  }
};

// Frame ranges of one split as [begin, end) pairs: [b, e] is one range, [b0, e0, b1, e1, ...]
// several, increasing and disjoint. A split of several ranges is their frames in order, with a
// sequence bound between ranges so that no window spans a gap. An empty list means "not set".
struct SplitOptions {
  std::vector<int64_t> reference;
  std::vector<int64_t> query;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("reference", reference);
    v("query", query);
  }
  bool is_set() const { return !reference.empty() || !query.empty(); }
};

struct SplitsOptions {
  SplitOptions train;  // unset: the whole traversals
  SplitOptions val;    // unset: no validation (the best checkpoint is the last epoch)
  SplitOptions test;   // unset: train reports no test block; eval uses the whole traversals

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v.section("train", train);
    v.section("val", val);
    v.section("test", test);
  }
  const SplitOptions& operator[](SplitName name) const {
    return name == SplitName::kTrain ? train : name == SplitName::kVal ? val : test;
  }
};

// Radii in position units (frames or metres), as the release's posDistThr / nonTrivPosDistSqThr.
struct RadiusOptions {
  double eval = 10.0;            // a retrieved reference frame within this radius is a true match
  double train_positive = 10.0;  // non-trivial positives: reference frames within this radius
  double train_negative = 40.0;  // potential negatives: reference frames farther than this

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("eval", eval);
    v("train_positive", train_positive);
    v("train_negative", train_negative);
  }
};

// The authors' data release (data.source: seqnet-release): ROOT/descData/<descriptors>/*.npy
// next to ROOT/structFiles/ (see data/release/release_layout.h). The release defines the
// splits and radii; loading fills data.splits and data.radius from it.
struct ReleaseOptions {
  std::string root;                           // the release folder (holds descData/ and structFiles/)
  std::string dataset = "nordland-sw";        // nordland-sw | nordland-sf | oxford-v1.0 | oxford-pnv |
                                              // msls-amman | msls-austin | msls-melbourne
  std::string descriptors = "netvlad-pytorch";  // the subfolder of ROOT/descData/ to read
  double eval_radius = 0;  // localisation radius; 0 = the paper's (10 frames Nordland, 10 m Oxford, 20 m MSLS)

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("root", root);
    v("dataset", dataset);
    v("descriptors", descriptors);
    v("eval_radius", eval_radius);
  }
  void check(const std::string& prefix) const;
};

struct DataOptions {
  DataSource source = DataSource::kSynthetic;  // synthetic | files | seqnet-release
  SimulatorOptions synthetic;        // used when source == synthetic
  TraversalFilesOptions reference;   // used when source == files
  TraversalFilesOptions query;
  ReleaseOptions seqnet_release;     // used when source == seqnet-release
  SplitsOptions splits;              // seqnet-release: filled from the release when loading
  RadiusOptions radius;              // seqnet-release: filled from the release when loading
  DescribeOptions describe;          // how data.reference.images / data.query.images become descriptors
  // Drops this share of each split's query frames at random (after its ranges are selected,
  // so split ranges keep the files' frame numbers), keeping positions: a query that drives
  // 1 / (1 - share) times faster on average, with uneven gaps, as when frames are lost. 0 (the
  // default) keeps every frame. The draws are a fixed function of query_frame_drop_seed and
  // the split (train, val and test drop independently).
  double query_frame_drop = 0;
  int64_t query_frame_drop_seed = 1;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("source", source);
    v.section("synthetic", synthetic);
    v.section("reference", reference);
    v.section("query", query);
    v.section("seqnet_release", seqnet_release);
    v.section("splits", splits);
    v.section("radius", radius);
    v.section("describe", describe);
    v("query_frame_drop", query_frame_drop);
    v("query_frame_drop_seed", query_frame_drop_seed);
  }
  void check(const std::string& prefix) const;
};

// Both traversals, whole, and the options they were loaded with, resolved.
struct Dataset {
  Traversal reference;
  Traversal query;
  // The data section as loaded: the given options, except that for source seqnet-release the
  // splits and radii are the release's (see release_dataset.h). Everything downstream (splits,
  // radii, the run folder's config.yaml) reads these, never the unresolved input.
  DataOptions options;
};

}  // namespace seqmatchnet
