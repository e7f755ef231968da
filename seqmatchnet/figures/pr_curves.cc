#include "seqmatchnet/figures/pr_curves.h"

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/plot/line_plot.h"

namespace seqmatchnet {

PrCurve pr_curve(const std::string& name, const RecallReport& report) {
  if (!report.precision_recall) throw UserError(name + ": the evaluation has no precision-recall curve");
  return {name, *report.precision_recall};
}

void write_pr_curves(const std::string& path, const std::vector<PrCurve>& curves, const std::string& title,
                     plot::Size size) {
  std::vector<plot::Series> series;
  for (const PrCurve& c : curves) {
    if (c.pr.recall.empty()) continue;
    series.push_back({fmt::format("{} (AUC {:.3f})", c.name, c.pr.auc), c.pr.recall, c.pr.precision});
  }
  if (series.empty()) throw UserError(path + ": no precision-recall curve has a point to plot");
  plot::LinePlotOptions options;
  options.title = title;
  options.x_label = "recall";
  options.y_label = "precision";
  options.y_range = {{0.0, 1.0}};
  options.size = size;
  plot::write_line_plot(path, series, options);
}

}  // namespace seqmatchnet
