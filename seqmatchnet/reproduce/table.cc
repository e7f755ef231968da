#include "seqmatchnet/reproduce/table.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/figures/pr_curves.h"
#include "seqmatchnet/figures/recall_curves.h"
#include "seqmatchnet/report/run_report.h"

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

// What a column's test data is, when it is not the paper's: "simulated stand-in" for the route
// simulator, else the stand-in's own description ("Nordland 64x32 real frames (stand-in for ...)");
// empty for the authors' released data.
std::string stand_in_label(const ReproduceReport& report, const std::string& column) {
  for (const CellResult& c : report.cells) {
    if (c.column != column || !c.stand_in) continue;
    return c.simulated ? std::string("simulated stand-in") : c.test_data;
  }
  return "";
}

// The title's note on the data: every column simulated, some stand-ins of real data, or none.
std::string title_note(const Suite& suite, const ReproduceReport& report) {
  bool any = false, all_simulated = true;
  for (const auto& c : suite.columns) {
    for (const CellResult& cell : report.cells) {
      if (cell.column != c.name || !cell.stand_in) continue;
      any = true;
      all_simulated = all_simulated && cell.simulated;
      break;
    }
  }
  if (!any) return "";
  return all_simulated ? " — simulated stand-ins, not the paper's data" : " — stand-ins, not the paper's data (see Data)";
}

std::string column_heading(const ReproduceReport& report, const std::string& column) {
  const std::string label = stand_in_label(report, column);
  return label.empty() ? column : column + " (" + label + ")";
}

// A cell of the page's table: ours, the paper's and the difference, one to a line.
std::string cell_lines(const CellResult* cell, const PublishedRecall* paper) {
  if (!cell || (!cell->done && cell->reason.empty())) return "not run";
  if (!cell->done) return "n/a";
  std::string text = "ours " + triple(cell->at(1), cell->at(5), cell->at(20), false);
  if (cell->pr_auc >= 0) text += fmt::format("\nPR-AUC {:.2f}", cell->pr_auc);
  if (paper) {
    text += "\npaper " + triple((*paper)[0], (*paper)[1], (*paper)[2], false);
    text += "\ndiff " + triple(cell->at(1) - (*paper)[0], cell->at(5) - (*paper)[1], cell->at(20) - (*paper)[2], true);
  }
  return text;
}

}  // namespace

std::string format_table_html(const Suite& suite, const ReproduceReport& report, const std::string& out) {
  report::HtmlPage page(suite.title + title_note(suite, report), std::filesystem::absolute(out).lexically_normal().string());
  page.heading("Table");
  page.paragraph("Recall@1/5/20 per cell: ours (with the area under our precision-recall curve of accepting each best "
                 "match by its confidence; the paper reports none), the published value, and ours minus published.");
  std::vector<std::string> header{"Method"};
  for (const auto& c : suite.columns) header.push_back(column_heading(report, c.name));
  std::vector<std::vector<std::string>> rows;
  for (const SuiteRow& row : suite.rows) {
    std::vector<std::string> r{row.name};
    for (const auto& c : suite.columns) r.push_back(cell_lines(find_cell(report, row.name, c.name), find_published(row, c.name)));
    rows.push_back(r);
  }
  page.table(header, rows);
  page.heading("Data");
  std::vector<std::pair<std::string, std::string>> data;
  for (const auto& c : suite.columns) {
    std::string what = "-";
    for (const CellResult& cell : report.cells) {
      if (cell.column != c.name) continue;
      if (!cell.test_data.empty()) what = cell.test_data;
      if (cell.done) what += fmt::format(" (localisation radius {}, {} queries)", cell.radius, cell.num_queries);
      if (cell.done) break;
    }
    data.push_back({c.name, what});
  }
  page.facts(data);
  std::vector<std::vector<std::string>> skipped;
  for (const CellResult& cell : report.cells)
    if (!cell.done && !cell.reason.empty()) skipped.push_back({cell.row, cell.column, cell.reason});
  if (!skipped.empty()) {
    page.subheading("Cells not run");
    page.table({"row", "column", "why"}, skipped);
  }
  if (!suite.not_implemented.empty()) {
    page.subheading("Rows of the paper not implemented");
    std::vector<std::vector<std::string>> rows_not;
    for (const auto& [name, reason] : suite.not_implemented) rows_not.push_back({name, reason});
    page.table({"row", "why"}, rows_not);
  }
  report::add_folder_figures(page, out);
  const std::string provenance_file = (std::filesystem::path(out) / "provenance.json").string();
  if (std::filesystem::exists(provenance_file)) {
    std::ifstream in(provenance_file);
    try {
      report::add_provenance(page, nlohmann::json::parse(in));
    } catch (const nlohmann::json::exception&) {
      page.paragraph(provenance_file + ": not JSON; left out.");
    }
  }
  return page.html();
}

std::string format_table_markdown(const Suite& suite, const ReproduceReport& report) {
  std::ostringstream s;
  s << "# " << suite.title << title_note(suite, report) << "\n\n";
  s << "Recall@1/5/20 per cell: ours (with the area under our precision-recall curve of accepting each best "
       "match by its confidence; the paper reports none), the published value, and ours minus published.\n\n";
  s << "| Method |";
  for (const auto& c : suite.columns) s << " " << column_heading(report, c.name) << " |";
  s << "\n|---|";
  for (size_t i = 0; i < suite.columns.size(); ++i) s << "---|";
  s << "\n";
  for (const SuiteRow& row : suite.rows) {
    s << "| " << row.name << " |";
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

void write_suite_outputs(const Suite& suite, const ReproduceReport& report, const std::string& out) {
  write_text_file((std::filesystem::path(out) / "table.md").string(), format_table_markdown(suite, report));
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
    const std::string on = column_heading(report, c.name);
    // Wider than the default: a suite's many rows put the legend beside the plot.
    const plot::Size size{1400, 650};
    write_recall_curves((std::filesystem::path(out) / "figures" / ("recall_at_n_" + slug(c.name) + ".png")).string(),
                        curves, suite.name + ": Recall@N on " + on, size);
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
                    suite.name + ": precision-recall on " + on, size);
  }
  write_text_file((std::filesystem::path(out) / "report.html").string(), format_table_html(suite, report, out));
}

}  // namespace seqmatchnet
