#pragma once
// report.html: a run folder on one page. What `train`, `eval` and `figures` wrote into their
// folder (metrics.json, config.yaml, provenance.json, log.txt and the figures), laid out to be
// read rather than opened file by file: the results table, the training curve, the
// precision-recall curves, every figure of the folder, the configuration and where the numbers
// came from. Self-contained (report/html_page.h): the figures are embedded.
//
// The page is made from the folder's files alone, so `seqmatchnet report DIR` can make it again
// for any run, also one written before reports existed.

#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/report/html_page.h"

namespace seqmatchnet {
namespace report {

// The kind of run a folder holds, from its metrics.json: train (a "history"), figures (a
// "distance_profile"), eval (a "recall").
enum class RunKind { kTrain, kEval, kFigures };

// The page of the run in `dir`. Throws UserError naming dir/metrics.json when it is missing, is
// not JSON, or is none of the kinds above; and naming a figure that cannot be read.
std::string run_report_html(const std::string& dir);

// Writes dir/report.html (atomically) and returns its path.
std::string write_run_report(const std::string& dir);

// Parts that other pages (a reproduce suite's) share:
// a "Figures" section of every .png / .svg in `dir` and dir/figures, in name order (none: no section);
void add_folder_figures(HtmlPage& page, const std::string& dir);
// a "Provenance" section of a provenance.json: command, time, build, machine, inputs and their
// hashes, then the whole file folded (null: no section).
void add_provenance(HtmlPage& page, const nlohmann::json& provenance);

}  // namespace report
}  // namespace seqmatchnet
