#pragma once
// What a VPR researcher looks at first: query images beside the places they were matched to.
// matches.png is a grid of query frames (rows, evenly spaced over the split); beside each, the
// reference frame single-frame matching picked, the one sequence matching picked, and the
// ground truth (the reference frame nearest the query's position). A pick is framed green when
// it lies within the localisation radius of the query, red when not, and labelled with its
// reference frame, distance and confidence (eval's: 0 certain, 1 another place matches as well).
// One sees at a glance what sequences fix.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

struct MatchPick {
  int64_t reference = -1;  // split index of the picked reference frame (-1: none)
  double distance = 0;
  double confidence = 1;
  bool correct = false;
};

struct MatchExample {
  int64_t query = 0;   // split index of the query frame
  MatchPick single;    // L = 1
  MatchPick sequence;  // L = seq_len
  int64_t truth = 0;   // split index of the reference frame nearest the query's position
};

struct MatchExamplesOptions {
  int64_t examples = 8;  // query frames, evenly spaced over those with a window
  int64_t seq_len = 5;
  double radius = 10;    // a pick within this distance of the query's position is correct
  Aggregation aggregation = Aggregation::kShiftedDiagonal;
};

// The picks of `model` (raw descriptors when empty) for `examples` query frames of `split`.
// UserError when examples < 1.
std::vector<MatchExample> match_examples(FrameEncoder model, const SplitData& split, const MatchExamplesOptions& options,
                                         const torch::Device& device);

// The image of a frame of the split, and its name (e.g. its file name): reference (true) or
// query (false), by split index.
using SplitFrameImage = std::function<cv::Mat(bool reference, int64_t index)>;
using SplitFrameName = std::function<std::string(bool reference, int64_t index)>;

// Draws the grid to `path` (.png), written atomically. `title` heads it.
void write_matches_figure(const std::string& path, const std::vector<MatchExample>& examples,
                          const SplitFrameImage& image_of, const SplitFrameName& name_of, int64_t seq_len,
                          const std::string& title);

}  // namespace seqmatchnet
