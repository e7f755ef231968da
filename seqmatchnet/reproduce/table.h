#pragma once
// The suite's results in the paper's layout: rows x columns of Recall@1/5/20, the published
// value beside ours and the difference; and Recall@N curves per column.

#include <string>

#include "seqmatchnet/reproduce/runner.h"
#include "seqmatchnet/reproduce/suite.h"

namespace seqmatchnet {

// Markdown: the title (with "simulated stand-in" when the data was), one line per row, each
// cell "ours 0.80/0.91/0.97 (PR-AUC 0.85) | paper 0.76/0.89/0.97 | diff +0.04/+0.02/+0.00", then the data
// each column used, the rows not implemented and why, and the time taken.
std::string format_table_markdown(const Suite& suite, const ReproduceReport& report, bool synthetic);

// CSV, one line per cell: row,column,status,data,ours_r1,ours_r5,ours_r20,paper_r1,...,diff_r20,...,
// pr_auc,recall_at_100p
std::string format_table_csv(const Suite& suite, const ReproduceReport& report);

// table.md, table.csv, figures/recall_at_n_<column>.png and figures/pr_curve_<column>.png (one
// curve per row, the latter with each row's PR-AUC) in `out`.
void write_suite_outputs(const Suite& suite, const ReproduceReport& report, bool synthetic, const std::string& out);

}  // namespace seqmatchnet
