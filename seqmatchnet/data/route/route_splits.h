#pragma once
// Train, val and test splits of two traversals of one route, cut by distance along the route:
// what `dataset stub` writes into the experiment file, so that training, the choice of
// best.pt and the test each see places of their own.
//
//   const RouteSplits s = split_by_distance(reference_positions, query_positions, {70, 10, 20}, 10, 5);
//   s.train.reference  // [begin, end) frame ranges, as data.splits.train.reference takes them
//
// The rule:
//   1. the reference is measured along its frames (the sum of the distances between consecutive
//      frames, a jump between sequences included) and cut at the shares' boundaries: with
//      70 / 10 / 20, train is the first 70 % of its length, val the next 10 %, test the rest;
//   2. a gap of `gap_metres` (the positive radius) starts val and test: reference frames less than
//      that past a boundary belong to no split, so that no place is in two of them;
//   3. a query frame joins the split of its nearest reference frame (Euclidean), unless that one
//      lies in a gap or a reference frame of another split is within gap_metres of the query
//      frame: its positives and its localisation stay inside one split.
// Each split is then its frames as runs of consecutive indices. A share of 0 leaves that split
// out (empty ranges).

#include <cstdint>
#include <string>
#include <vector>

#include "seqmatchnet/common/matrix.h"

namespace seqmatchnet {

// Percentages of the route's length (they must sum to 100).
struct RouteSplitShares {
  double train = 70;
  double val = 10;
  double test = 20;
};

struct RouteSplit {
  std::vector<int64_t> reference;  // [b0, e0, b1, e1, ...] frame ranges, increasing, disjoint
  std::vector<int64_t> query;
  double from_metres = 0, to_metres = 0;  // the stretch of the reference's length it covers
  int64_t reference_frames = 0, query_frames = 0;
};

struct RouteSplits {
  RouteSplit train, val, test;
  double route_metres = 0;  // the reference's length along its frames
  double gap_metres = 0;
};

// The rule above. reference_positions [N, 2], query_positions [M, 2]: easting, northing in metres
// (a traversal folder's positions.npy). Throws UserError when the shares are negative or do not
// sum to 100, and, naming `reference_name` or `query_name`, when a split with a share has no run
// of at least `min_frames` consecutive frames in that traversal (too short a route for it:
// "route/summer/: the val split (10 % of 195 m, less the 10 m gap) holds no 5 consecutive frames
// (at most 2) ...").
RouteSplits split_by_distance(const Matrix<double>& reference_positions, const Matrix<double>& query_positions,
                              const RouteSplitShares& shares, double gap_metres, int64_t min_frames,
                              const std::string& reference_name, const std::string& query_name);

// "70,10,20" (train, val, test) to shares. UserError naming `option` for anything but three
// numbers >= 0 that sum to 100.
RouteSplitShares parse_split_shares(const std::string& text, const std::string& option);

}  // namespace seqmatchnet
