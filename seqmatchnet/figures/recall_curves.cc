#include "seqmatchnet/figures/recall_curves.h"

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/plot/line_plot.h"

namespace seqmatchnet {

std::vector<int64_t> recall_n_values(int64_t max_n) {
  std::vector<int64_t> n;
  for (int64_t i = 1; i <= max_n; ++i) n.push_back(i);
  return n;
}

RecallCurve recall_curve(const std::string& name, const RecallReport& report) {
  return {name, report.recall_at, report.recall};
}

void write_recall_curves(const std::string& path, const std::vector<RecallCurve>& curves, const std::string& title,
                         plot::Size size) {
  if (curves.empty()) throw UserError(path + ": no recall curves to plot");
  std::vector<plot::Series> series;
  for (const RecallCurve& c : curves) {
    if (c.n.empty() || c.n.size() != c.recall.size()) {
      throw UserError(path + ": recall curve '" + c.name + "' needs as many Recall@N values as N values, at least one");
    }
    plot::Series s{c.name, {}, c.recall};
    for (size_t i = 0; i < c.n.size(); ++i) {
      if (c.n[i] < 1) throw UserError(path + ": recall curve '" + c.name + "' has N = " + std::to_string(c.n[i]) + ", expected >= 1");
      if (!(c.recall[i] >= 0 && c.recall[i] <= 1)) {
        throw UserError(path + ": recall curve '" + c.name + "' has a recall outside [0, 1]");
      }
      s.x.push_back(static_cast<double>(c.n[i]));
    }
    series.push_back(std::move(s));
  }
  plot::LinePlotOptions options;
  options.title = title;
  options.x_label = "N - number of top retrieved candidates";
  options.y_label = "Recall@N";
  options.log_x = true;
  options.y_range = {{0.0, 1.0}};
  options.size = size;
  plot::write_line_plot(path, series, options);
}

}  // namespace seqmatchnet
