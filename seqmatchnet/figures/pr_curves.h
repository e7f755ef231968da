#pragma once
// Precision-recall curves of several evaluations on one plot (recall on x, precision on y, both
// in [0, 1]), each labelled with its AUC: whether a robot can trust its best match, and at what
// threshold (eval/precision_recall.h).

#include <string>
#include <vector>

#include "seqmatchnet/eval/recall.h"
#include "seqmatchnet/plot/figure.h"

namespace seqmatchnet {

struct PrCurve {
  std::string name;  // legend text (the AUC is appended)
  PrecisionRecall pr;
};

// The curve of a report; UserError when the report has no precision_recall.
PrCurve pr_curve(const std::string& name, const RecallReport& report);

// Plots the curves in order, each legend entry with its AUC; a curve without points (no query
// accepted) is left out. Throws UserError naming `path` when no curve has a point; and as
// plot::write_line_plot.
void write_pr_curves(const std::string& path, const std::vector<PrCurve>& curves, const std::string& title,
                     plot::Size size = {});

}  // namespace seqmatchnet
