#pragma once
// Recall@N curves of several methods on one plot (N on a log axis, recall in [0, 1]): raw
// descriptors vs trained, single-frame vs sequence matching, or a whole suite of runs.
//
//   EvalOptions eval;
//   eval.recall_at = recall_n_values(100);  // N = 1..100
//   const RecallReport raw = evaluate(SeqMatchTransform{nullptr}, split, eval, radius, device);
//   write_recall_curves("recall_at_n.png", {recall_curve("raw", raw), {"SeqSLAM", n, r}}, "Nordland test");

#include <string>
#include <vector>

#include "seqmatchnet/eval/recall.h"
#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {

struct RecallCurve {
  std::string name;            // legend text
  std::vector<int64_t> n;      // N values, ascending, >= 1
  std::vector<double> recall;  // Recall@N, as many as n
};

// N = 1 .. max_n: the recall_at of an evaluation whose curve is to be drawn.
std::vector<int64_t> recall_n_values(int64_t max_n = 100);

// The curve of a report (its recall_at and recall).
RecallCurve recall_curve(const std::string& name, const RecallReport& report);

// Plots the curves, each in its own colour, in order, against N (log x, 1, 2, 5, ... labelled)
// with recall from 0 to 1. Throws UserError naming `path` when there are no curves, a curve is
// empty or its lengths differ, an N < 1 or a recall outside [0, 1]; and as plot::write_line_plot.
void write_recall_curves(const std::string& path, const std::vector<RecallCurve>& curves, const std::string& title,
                         plot::Size size = {});

}  // namespace seqmatchnet
