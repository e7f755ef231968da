#pragma once
// Runs every cell of a suite: trains (once per distinct training setup), evaluates the best
// checkpoint on the cell's test dataset, and keeps each finished step on disk so that an
// interrupted batch resumes where it stopped.
//
// Output folder:
//   train/<dataset>-<hash>/   an ordinary train run (config.yaml, metrics.json, checkpoints/) plus
//                             distance_profile.png (the paper's Figure 2 for that model);
//                             done when metrics.json exists, resumed from last.pt otherwise
//   cells/<row>__<column>.json  the cell's evaluation (Recall@1..100, the data it used, seconds)
//   table.md, table.csv, figures/   written by reproduce/table.h (write_suite_outputs)

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/reproduce/suite.h"

namespace seqmatchnet {

struct ReproduceOptions {
  std::string out;                     // output folder (required)
  bool synthetic = false;              // every dataset replaced by its first available stand-in
  std::string release_root;            // empty = the suite's release_root
  std::vector<std::string> overrides;  // --set key=value, applied to every cell last
};

// Where a dataset's data comes from for this run.
struct DatasetSource {
  bool available = false;
  std::string reason;                    // why not, when not available
  std::string description;               // "seqnet-release nordland-sw" or the stand-in's description
  bool stand_in = false;
  bool simulated = false;                // a stand-in whose data is the route simulator (data.source: synthetic)
  std::vector<std::string> assignments;  // experiment keys that select the data (and its training settings)
};

struct CellResult {
  std::string row, column;
  bool done = false;
  std::string reason;              // why the cell did not run
  std::string test_data;           // DatasetSource::description of the test dataset
  std::string train_data;          // of the training dataset; empty = raw descriptors
  bool stand_in = false;
  bool simulated = false;          // the test data is the route simulator (a stand-in of real frames is not)
  std::vector<double> recall;      // Recall@1..100 at the test dataset's radius
  double radius = 0;
  int64_t num_queries = 0;
  // Precision-recall of accepting each best match by its confidence (eval/precision_recall.h);
  // -1 in cell files written before they were recorded (the table shows "-").
  double pr_auc = -1;
  double recall_at_100p = -1;
  // Its curve (PrecisionRecall::precision / recall, at most 200 points) for the suite's
  // figures/pr_curve_<column>.png; empty in older cell files.
  std::vector<double> pr_precision, pr_recall;
  double train_seconds = 0, eval_seconds = 0;

  double at(int64_t n) const { return recall.at(static_cast<size_t>(n - 1)); }
  nlohmann::json to_json() const;
  static CellResult from_json(const nlohmann::json& j);
};

struct ReproduceReport {
  std::vector<CellResult> cells;  // row-major over the suite's rows and columns
  double seconds = 0;             // wall time of this invocation
  int64_t cells_run = 0;          // cells computed now (others came from disk or were unavailable)
};

// The data of dataset `key` for this run (a stand-in with options.synthetic).
DatasetSource resolve_dataset_source(const Suite& suite, const std::string& key, const ReproduceOptions& options);

// Runs every cell. A stop request (SIGTERM, Ctrl-C) during a training ends the suite with
// Interrupted after that training saved its position; running the suite again resumes it.
ReproduceReport run_suite(const Suite& suite, const ReproduceOptions& options);

// Thrown by run_suite when a stop request interrupted a training.
struct Interrupted : std::runtime_error {
  Interrupted(const std::string& where, const std::string& run_dir)
      : std::runtime_error("stopped at " + where + " of " + run_dir), run_dir(run_dir) {}
  std::string run_dir;
};

// File-name-safe form of a row or column name: "Single / SeqMatch" -> "single-seqmatch".
std::string slug(const std::string& name);

}  // namespace seqmatchnet
