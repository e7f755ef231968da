#pragma once
// The `match` section of an experiment: how sequence distances are computed, everywhere they
// are (evaluation, validation, negative mining, figures, `seqmatchnet match`).

#include <string>

#include "seqmatchnet/config/fields.h"
#include "seqmatchnet/match/sequence_distance.h"

namespace seqmatchnet {

struct MatchOptions {
  // shifted (default) | conv2d. Both compute paper Eq. 4 to the same numbers (tests/match);
  // shifted sums the L diagonals by slice additions, far faster on the CPU than conv2d
  // (`seqmatchnet bench` times both); conv2d is the paper's formulation, for checking.
  Aggregation aggregation = Aggregation::kShiftedDiagonal;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("aggregation", aggregation);
  }
  void check(const std::string&) const {}  // every value the type holds is valid
};

}  // namespace seqmatchnet
