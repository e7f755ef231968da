#pragma once
// The authors' data release (SeqNet / SeqMatchNet) as plain data: which files make up each
// dataset, and what the struct files say about its splits, positions and radii.
//
// A release root folder holds
//   ROOT/descData/<descriptors>/<name>.npy    float32 [N, D] per traversal (NetVLAD: D = 4096),
//                                             published separately by the authors
//   ROOT/structFiles/*.db                     dataset description structs (db_struct.h)
//   ROOT/structFiles/imageNamesFiles/*.txt    one image name per line: line k names row k of
//                                             the traversal's descriptor file
//   ROOT/structFiles/seqBoundsFiles/*.txt     MSLS only: "start end" per frame, end exclusive
//
// The splits are the frames each split's struct file names, found by exact name in the names
// file (this recovers the indices of the release's pickled oxford-*_splitInds.npz without
// Python). Positions come from the structs' utmDb / utmQ at those frames.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/release/release_presets.h"

namespace seqmatchnet {

// Frames as contiguous [begin, end) ranges, increasing and disjoint.
using FrameRanges = std::vector<std::pair<int64_t, int64_t>>;

struct ResolvedReleaseTraversal {
  ReleaseTraversalPaths files;
  int64_t rows = 0;             // lines of the names file: the rows the descriptor file must have
  Matrix<double> positions;     // [rows, dims] from the structs; NaN at frames no struct names
  Matrix<int64_t> seq_bounds;   // [rows, 2] [start, end) per frame, or empty (one sequence)
};

struct ResolvedReleaseSplit {
  std::string struct_file;  // full path
  FrameRanges reference;
  FrameRanges query;
};

struct ResolvedRelease {
  ReleasePreset preset;
  ResolvedReleaseTraversal reference;
  ResolvedReleaseTraversal query;
  ResolvedReleaseSplit train, val, test;
  double train_positive = 0;  // sqrt(nonTrivPosDistSqThr) of the train struct
  double train_negative = 0;  // posDistThr of the train struct
  double eval_radius = 0;     // the preset's paper radius
};

// Reads the struct, names and sequence bound files of `dataset` under `root` (the descriptor
// files are not touched). Throws UserError naming the file on anything missing or inconsistent:
// a struct name absent from the names file names both files; two structs that disagree about a
// frame's position name both; a bounds file whose row count differs from the names file, or a
// frame outside its own bound, names the bounds file.
ResolvedRelease resolve_release(const std::string& root, const std::string& dataset,
                                 const std::string& descriptors_subfolder);

// Sorted, distinct frame indices as contiguous ranges: {3, 4, 5, 9} -> {[3, 6), [9, 10)}.
FrameRanges to_frame_ranges(std::vector<int64_t> frames);

}  // namespace seqmatchnet
