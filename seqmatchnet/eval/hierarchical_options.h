#pragma once
// The `eval.hierarchical` section: hierarchical retrieval (HVPR, match/hierarchical_retriever.h),
// a sequence-descriptor model's top k windows re-ranked by sequence matching with the model
// being evaluated (its checkpoint; the raw descriptors without one).

#include <string>

#include "seqmatchnet/config/fields.h"

namespace seqmatchnet {

struct HierarchicalOptions {
  // The shortlist model: "" = off (plain retrieval); a SeqNet checkpoint, a train run folder
  // (its checkpoints/best.pt), or smoothing | delta (the fixed descriptors).
  std::string shortlist;
  int64_t k = 20;  // windows shortlisted per query and re-ranked (the SeqNet paper's 20)

  bool enabled() const { return !shortlist.empty(); }

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("shortlist", shortlist);
    v("k", k);
  }
  void check(const std::string& prefix) const {
    require(k >= 1, prefix, "k", "K >= 1 windows to re-rank per query, got " + std::to_string(k));
  }
};

}  // namespace seqmatchnet
