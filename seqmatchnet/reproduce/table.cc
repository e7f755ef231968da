#include "seqmatchnet/reproduce/table.h"

#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/figures/pr_curves.h"
#include "seqmatchnet/figures/recall_curves.h"

namespace seqmatchnet {

namespace {

constexpr int64_t kTableN[] = {1, 5, 20};

const CellResult* find_cell(const ReproduceReport& report, const std::string& row, const std::string& column) {
  for (const CellResult& c : report.cells)
    if (c.row == row && c.column == column) return &c;
  return nullptr;
}

const PublishedRecall* find_published(const SuiteRow& row, const std::string& column) {
  const auto it = row.published.find(column);
  return it == row.published.end() ? nullptr : &it->second;
}

std::string triple(double a, double b, double c, bool sign) {
  return sign ? fmt::format("{:+.2f}/{:+.2f}/{:+.2f}", a, b, c) : fmt::format("{:.2f}/{:.2f}/{:.2f}", a, b, c);
}

std::string cell_text(const CellResult* cell, const PublishedRecall* paper) {
  std::string ours = "not run";
  if (cell && cell->done) {
    ours = triple(cell->at(1), cell->at(5), cell->at(20), false) +
           (cell->pr_auc >= 0 ? fmt::format(" (PR-AUC {:.2f})", cell->pr_auc) : std::string(" (PR-AUC -)"));
  }
  else if (cell && !cell->reason.empty()) ours = "n/a";
  std::string text = "ours " + ours;
  if (paper) {
    text += " · paper " + triple((*paper)[0], (*paper)[1], (*paper)[2], false);
    if (cell && cell->done)
      text += " · diff " + triple(cell->at(1) - (*paper)[0], cell->at(5) - (*paper)[1], cell->at(20) - (*paper)[2], true);
  }
  return text;
}

}  // namespace

std::string format_table_markdown(const Suite& suite, const ReproduceReport& report, bool synthetic) {
  std::ostringstream s;
  const std::string tag = synthetic ? " (simulated stand-in)" : "";
  s << "# " << suite.title << (synthetic ? " — simulated stand-in, not the paper's data" : "") << "\n\n";
  s << "Recall@1/5/20 per cell: ours (with the area under our precision-recall curve of accepting each best "
       "match by its confidence; the paper reports none), the published value, and ours minus published.\n\n";
  s << "| Method |";
  for (const auto& c : suite.columns) s << " " << c.name << " |";
  s << "\n|---|";
  for (size_t i = 0; i < suite.columns.size(); ++i) s << "---|";
  s << "\n";
  for (const SuiteRow& row : suite.rows) {
    s << "| " << row.name << tag << " |";
    for (const auto& c : suite.columns) s << " " << cell_text(find_cell(report, row.name, c.name), find_published(row, c.name)) << " |";
    s << "\n";
  }
  s << "\n## Data\n\n";
  for (const auto& c : suite.columns) {
    std::string data = "-", radius;
    for (const CellResult& cell : report.cells) {
      if (cell.column != c.name) continue;
      if (!cell.test_data.empty()) data = cell.test_data;
      if (cell.done) radius = fmt::format(", localisation radius {}, {} queries", cell.radius, cell.num_queries);
    }
    s << "- " << c.name << ": " << data << radius << "\n";
  }
  bool any_skipped = false;
  for (const CellResult& cell : report.cells) {
    if (cell.done || cell.reason.empty()) continue;
    if (!any_skipped) s << "\n## Cells not run\n\n";
    any_skipped = true;
    s << "- " << cell.row << " / " << cell.column << ": " << cell.reason << "\n";
  }
  if (!suite.not_implemented.empty()) {
    s << "\n## Rows of the paper not implemented\n\n";
    for (const auto& [name, reason] : suite.not_implemented) s << "- " << name << ": " << reason << "\n";
  }
  double train = 0, eval = 0;
  for (const CellResult& cell : report.cells) {
    train += cell.train_seconds;
    eval += cell.eval_seconds;
  }
  s << fmt::format("\nTime: {:.1f} s in this run ({} cells computed; training {:.1f} s, evaluation {:.1f} s).\n",
                   report.seconds, report.cells_run, train, eval);
  return s.str();
}

std::string format_table_csv(const Suite& suite, const ReproduceReport& report) {
  std::ostringstream s;
  s << "row,column,status,data,stand_in,radius,queries,ours_r1,ours_r5,ours_r20,paper_r1,paper_r5,paper_r20,"
       "diff_r1,diff_r5,diff_r20,train_seconds,eval_seconds,pr_auc,recall_at_100p\n";
  const auto quoted = [](const std::string& t) {
    std::string q = "\"";
    for (char c : t) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  for (const SuiteRow& row : suite.rows) {
    for (const auto& c : suite.columns) {
      const CellResult* cell = find_cell(report, row.name, c.name);
      const PublishedRecall* paper = find_published(row, c.name);
      const bool done = cell && cell->done;
      s << quoted(row.name) << "," << quoted(c.name) << "," << (done ? "done" : cell ? "skipped" : "not run") << ","
        << quoted(cell ? (cell->done ? cell->test_data : cell->reason) : "") << "," << (cell && cell->stand_in ? 1 : 0)
        << "," << (done ? fmt::format("{}", cell->radius) : "") << "," << (done ? std::to_string(cell->num_queries) : "");
      for (int64_t n : kTableN) s << "," << (done ? fmt::format("{:.4f}", cell->at(n)) : "");
      for (int i = 0; i < 3; ++i) s << "," << (paper ? fmt::format("{:.2f}", (*paper)[i]) : "");
      for (int i = 0; i < 3; ++i) s << "," << (done && paper ? fmt::format("{:+.4f}", cell->at(kTableN[i]) - (*paper)[i]) : "");
      s << "," << (cell ? fmt::format("{:.1f}", cell->train_seconds) : "") << ","
        << (cell ? fmt::format("{:.1f}", cell->eval_seconds) : "") << ","
        << (done && cell->pr_auc >= 0 ? fmt::format("{:.4f}", cell->pr_auc) : "") << ","
        << (done && cell->recall_at_100p >= 0 ? fmt::format("{:.4f}", cell->recall_at_100p) : "") << "\n";
    }
  }
  return s.str();
}

void write_suite_outputs(const Suite& suite, const ReproduceReport& report, bool synthetic, const std::string& out) {
  write_text_file((std::filesystem::path(out) / "table.md").string(), format_table_markdown(suite, report, synthetic));
  write_text_file((std::filesystem::path(out) / "table.csv").string(), format_table_csv(suite, report));
  std::filesystem::create_directories(std::filesystem::path(out) / "figures");
  for (const auto& c : suite.columns) {
    std::vector<RecallCurve> curves;
    for (const CellResult& cell : report.cells) {
      if (cell.column != c.name || !cell.done) continue;
      RecallCurve curve{cell.row, recall_n_values(static_cast<int64_t>(cell.recall.size())), cell.recall};
      curves.push_back(curve);
    }
    if (curves.empty()) continue;
    const std::string on = c.name + (synthetic ? " (simulated stand-in)" : "");
    write_recall_curves((std::filesystem::path(out) / "figures" / ("recall_at_n_" + slug(c.name) + ".png")).string(),
                        curves, suite.name + ": Recall@N on " + on);
    std::vector<PrCurve> pr;
    for (const CellResult& cell : report.cells) {
      if (cell.column != c.name || !cell.done || cell.pr_precision.empty()) continue;
      PrCurve curve{cell.row, {}};
      curve.pr.auc = cell.pr_auc;
      curve.pr.recall_at_100p = cell.recall_at_100p;
      curve.pr.precision = cell.pr_precision;
      curve.pr.recall = cell.pr_recall;
      pr.push_back(std::move(curve));
    }
    if (pr.empty()) continue;  // cells from files written before the curves were kept
    write_pr_curves((std::filesystem::path(out) / "figures" / ("pr_curve_" + slug(c.name) + ".png")).string(), pr,
                    suite.name + ": precision-recall on " + on);
  }
}

}  // namespace seqmatchnet
