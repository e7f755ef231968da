#pragma once
// The suite's results in the paper's layout: rows x columns of Recall@1/5/20, the published
// value beside ours and the difference; and Recall@N curves per column.

#include <string>

#include "seqmatchnet/reproduce/runner.h"
#include "seqmatchnet/reproduce/suite.h"

namespace seqmatchnet {

// Markdown: the title (noting stand-ins when a column's data is one), one line per row, each
// cell "ours 0.80/0.91/0.97 (PR-AUC 0.85) · paper 0.76/0.89/0.97 · diff +0.04/+0.02/+0.00", then the data
// each column used, the rows not implemented and why, and the time taken. A column whose data
// is a stand-in says which in its heading: "(simulated stand-in)" for the route simulator, the
// stand-in's description for real frames standing in for the paper's data.
std::string format_table_markdown(const Suite& suite, const ReproduceReport& report);

// CSV, one line per cell: row,column,status,data,ours_r1,ours_r5,ours_r20,paper_r1,...,diff_r20,...,
// pr_auc,recall_at_100p
std::string format_table_csv(const Suite& suite, const ReproduceReport& report);

// The suite on one self-contained page: the table (ours, the paper's, the difference per cell),
// the data of each column, the cells not run, every figure of out/figures and the suite's
// provenance.json.
std::string format_table_html(const Suite& suite, const ReproduceReport& report, const std::string& out);

// table.md, table.csv, figures/recall_at_n_<column>.png and figures/pr_curve_<column>.png (one
// curve per row, the latter with each row's PR-AUC), and report.html in `out`.
void write_suite_outputs(const Suite& suite, const ReproduceReport& report, const std::string& out);

}  // namespace seqmatchnet
