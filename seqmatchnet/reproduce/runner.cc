#include "seqmatchnet/reproduce/runner.h"

#include "seqmatchnet/model/image_encoders.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/common/run_folder.h"
#include "seqmatchnet/config/yaml_reader.h"
#include "seqmatchnet/data/release/release_dataset.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/experiment/eval_inputs.h"
#include "seqmatchnet/experiment/image_sources.h"
#include "seqmatchnet/experiment/experiment_options.h"
#include "seqmatchnet/experiment/trainer_inputs.h"
#include "seqmatchnet/figures/distance_profile.h"
#include "seqmatchnet/runtime/device.h"
#include "seqmatchnet/experiment/model_provenance.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/report/run_report.h"
#include "seqmatchnet/model/checkpoint.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

// FNV-1a: a stable short name for a training setup (std::hash may differ between builds).
std::string stable_hash(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", h).substr(0, 10);
}

std::vector<std::string> concat(std::initializer_list<const std::vector<std::string>*> parts) {
  std::vector<std::string> out;
  for (const auto* p : parts) out.insert(out.end(), p->begin(), p->end());
  return out;
}

// Files a stand-in's data section names (the file part of "file.h5:/dataset").
std::vector<std::string> data_files(const YAML::Node& data) {
  std::vector<std::string> files;
  if (!data || !data["source"] || data["source"].as<std::string>() != choice_name(DataSource::kFiles)) return files;
  for (const char* traversal : {"reference", "query"}) {
    for (const char* key : {"descriptors", "pixels", "positions", "seq_bounds"}) {
      const YAML::Node v = data[traversal][key];
      if (!v || !v.IsScalar() || v.as<std::string>().empty()) continue;
      const std::string path = v.as<std::string>();
      const auto h5 = path.find(".h5:");
      files.push_back(h5 == std::string::npos ? path : path.substr(0, h5 + 3));
    }
  }
  return files;
}

// One process-wide cache of loaded datasets, keyed by their data section: suites evaluate many
// cells on the same data. Each Dataset holds its resolved options (a release's splits and radii).
// `pixel_channels`: what the cell's model reads (pixel_channels_for), part of the key.
const Dataset& cached_dataset(const DataOptions& options, int64_t pixel_channels) {
  static std::map<std::string, std::unique_ptr<Dataset>> cache;
  YAML::Emitter key;
  key << YamlWriter::write(options);
  auto& slot = cache[std::string(key.c_str()) + "\npixel channels " + std::to_string(pixel_channels)];
  if (!slot) slot = std::make_unique<Dataset>(load_experiment_dataset(options, torch::kCPU, pixel_channels));
  return *slot;
}

std::vector<std::string> recall_at_1_to_100() {
  YAML::Emitter e;
  e << YAML::Flow << YAML::BeginSeq;
  for (int n = 1; n <= 100; ++n) e << n;
  e << YAML::EndSeq;
  return {std::string("eval.recall_at=") + e.c_str()};
}

// Trains the setup `assignments` in `dir` unless a finished run is there; resumes a partial one.
double train_cell(const std::vector<std::string>& assignments, const std::string& dir, const std::string& what) {
  if (fs::exists(fs::path(dir) / "metrics.json")) return 0;
  const auto start = std::chrono::steady_clock::now();
  ExperimentOptions o = experiment_from_assignments(assignments, what);
  const torch::Device device = resolve_device(o.device);
  const Dataset& data = cached_dataset(o.data, pixel_channels_for(o.model));
  const bool resume = fs::exists(fs::path(dir) / "checkpoints" / "last.pt");
  o.data = data.options;
  RunFolder run(dir, RunFolderUse::kResume);  // finished runs were skipped above; a partial one resumes
  run.write_config(resolved_config_yaml(o));
  // One hash cache for the suite (out/.hash-cache.json): its runs share datasets.
  const std::string suite_cache = (fs::path(dir).parent_path().parent_path() / ".hash-cache.json").string();
  const nlohmann::json provenance = record_run_provenance(run, {&o.data, {}, device.str(), suite_cache, nullptr});
  TrainerInputs inputs = trainer_inputs(o, data, device, dir, resume);
  inputs.provenance_json = training_provenance_json(provenance, resolved_config_yaml(o));
  const TrainReport report = train_model(inputs);
  if (report.interrupted) throw Interrupted(report.interrupted_at, dir);
  record_training_results(dir, report);
  nlohmann::json metrics = report.to_json();
  metrics["seconds"] = seconds_since(start);
  // The paper's Figure 2 for this run: query-negative distance profiles of single-frame and
  // sequence mining under the trained model, on the training dataset's test split.
  const SplitData split = *select_split(data, SplitName::kTest, /*whole_if_unset=*/true, o.train.seq_len);
  const std::string best = (fs::path(dir) / "checkpoints" / "best.pt").string();
  const FrameEncoder model = load_model(best, device).frame_encoder();
  if (!model) {  // a SeqNet: Figure 2 profiles sequence matching of frame embeddings
    run.write_metrics(metrics);
    report::write_run_report(dir);
    return seconds_since(start);
  }
  DistanceProfileOptions profile_options;
  profile_options.seq_len = o.train.seq_len;
  profile_options.negative_radius = data.options.radius.train_negative;
  const DistanceProfile profile = distance_profile(model, split, profile_options, device);
  write_distance_profile((fs::path(dir) / "distance_profile.png").string(), profile,
                         fmt::format("{}: {} loss, {} mining", fs::path(dir).filename().string(), choice_name(o.train.loss),
                                     choice_name(o.train.mining)));
  metrics["distance_profile"] = {{"offsets", profile.offsets}, {"single", profile.single}, {"sequence", profile.sequence}};
  run.write_metrics(metrics);
  report::write_run_report(dir);  // the training run on one page, beside the suite's
  return seconds_since(start);
}

}  // namespace

std::string slug(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "x" : out;
}

// One field list for both directions of a cell file; fields a cell file lacks (one written by
// an earlier version) keep their defaults, so finished cells are not recomputed.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CellResult, row, column, done, reason, test_data, train_data,
                                                stand_in, simulated, recall, radius, num_queries, pr_auc, recall_at_100p,
                                                pr_precision, pr_recall, train_seconds, eval_seconds)

nlohmann::json CellResult::to_json() const { return *this; }

CellResult CellResult::from_json(const nlohmann::json& j) { return j.get<CellResult>(); }

DatasetSource resolve_dataset_source(const Suite& suite, const std::string& key, const ReproduceOptions& options) {
  const SuiteDataset& d = suite.datasets.at(key);
  DatasetSource src;
  if (options.synthetic) {
    const fs::path folder = fs::path(suite.file).parent_path() / "stand-ins";
    std::vector<std::string> missing;
    for (const std::string& name : d.stand_ins) {
      const std::string file = (folder / (name + ".yaml")).string();
      const YAML::Node root = load_yaml_file(file);
      if (!root.IsMap() || !root["description"] || !root["experiment"] || !root["experiment"].IsMap())
        throw UserError(file + ": expected a stand-in: description (text) and experiment (config keys)");
      bool present = true;
      for (const std::string& f : data_files(root["experiment"]["data"])) {
        if (!fs::exists(f)) {
          missing.push_back(name + " needs " + f);
          present = false;
        }
      }
      if (!present) continue;
      src.available = true;
      src.stand_in = true;
      const YAML::Node source = root["experiment"]["data"] ? root["experiment"]["data"]["source"] : YAML::Node();
      src.simulated = source && source.IsScalar() && source.as<std::string>() == "synthetic";
      src.description = root["description"].as<std::string>();
      src.assignments = flatten_assignments(root["experiment"]);
      return src;
    }
    src.reason = "no stand-in available (" + fmt::format("{}", fmt::join(missing, "; ")) + ")";
    return src;
  }
  if (d.release.empty()) {
    src.reason = d.label + " is not in the authors' data release; run with --synthetic for its stand-in";
    return src;
  }
  const std::string root = options.release_root.empty() ? suite.release_root : options.release_root;
  ReleaseOptions release;
  release.root = root;
  release.dataset = d.release;
  require_release_descriptor_files(release);  // fail before hours of other cells, not in the middle
  src.available = true;
  src.description = "authors' release: " + d.release;
  src.assignments = {"data.source=seqnet-release", "data.seqnet_release.root=" + root,
                     "data.seqnet_release.dataset=" + d.release};
  return src;
}

namespace {

// Every dataset the suite's cells test or train on, resolved once.
using DatasetSources = std::map<std::string, DatasetSource>;

// Resolving every source before anything is written means a bad suite or stand-in leaves no
// output folder behind.
DatasetSources resolve_all_sources(const Suite& suite, const ReproduceOptions& options) {
  DatasetSources sources;
  const auto resolve = [&](const std::string& key) {
    if (!sources.count(key)) sources.emplace(key, resolve_dataset_source(suite, key, options));
  };
  for (const SuiteRow& row : suite.rows) {
    for (const SuiteColumn& column : suite.columns) {
      resolve(column.test);
      if (!row.train_dataset(column.test).empty()) resolve(row.train_dataset(column.test));
    }
  }
  return sources;
}

// One cell of the grid with what it needs to run.
struct SuiteCell {
  const SuiteRow& row;
  const SuiteColumn& column;
  const DatasetSource& test;
  const DatasetSource* train;  // nullptr = raw descriptors
  std::string train_key;
  fs::path file;     // cells/<row>__<column>.json
  std::string what;  // names the cell in messages

  std::string label() const { return row.name + " / " + column.name; }
};

SuiteCell make_cell(const Suite& suite, const SuiteRow& row, const SuiteColumn& column, const DatasetSources& sources,
               const fs::path& out) {
  const std::string train_key = row.train_dataset(column.test);
  return SuiteCell{row,
              column,
              sources.at(column.test),
              train_key.empty() ? nullptr : &sources.at(train_key),
              train_key,
              out / "cells" / (slug(row.name) + "__" + slug(column.name) + ".json"),
              suite.file + ": cell '" + row.name + "' / '" + column.name + "'"};
}

CellResult read_cell_file(const fs::path& file) {
  std::ifstream in(file);
  return CellResult::from_json(nlohmann::json::parse(in));
}

// Why the cell cannot run ("" when its data is available).
std::string unavailable_reason(const SuiteCell& cell) {
  if (!cell.test.available) return cell.test.reason;
  if (cell.train && !cell.train->available) return cell.train->reason;
  return "";
}

// Trains the cell's setup (shared by every cell with the same assignments, so trained once);
// returns its best checkpoint.
std::string train_for_cell(const Suite& suite, const SuiteCell& cell, const ReproduceOptions& options, const fs::path& out,
                           CellResult& result) {
  result.train_data = cell.train->description;
  const std::vector<std::string> setup =
      concat({&suite.base, &cell.train->assignments, &cell.row.set, &cell.column.set, &options.overrides});
  std::string joined;
  for (const auto& a : setup) joined += a + "\n";
  const fs::path dir = out / "train" / (cell.train_key + "-" + stable_hash(joined));
  std::vector<std::string> named = setup;
  named.push_back("name=" + suite.name + "-" + dir.filename().string());
  result.train_seconds = train_cell(named, dir.string(), cell.what);
  return (dir / "checkpoints" / "best.pt").string();
}

// Evaluates `checkpoint` (empty = raw descriptors) on the cell's test dataset, Recall@1..100.
// `shortlist`: the HVPR shortlist's checkpoint ("" = none).
void evaluate_cell(const Suite& suite, const SuiteCell& cell, const ReproduceOptions& options, const std::string& checkpoint,
                   const std::string& shortlist, CellResult& result) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> full_recall = recall_at_1_to_100();
  if (!shortlist.empty()) full_recall.push_back("eval.hierarchical.shortlist=" + shortlist);
  const ExperimentOptions o = experiment_from_assignments(
      concat({&suite.base, &cell.test.assignments, &cell.row.set, &cell.column.set, &options.overrides, &full_recall}),
      cell.what);
  const torch::Device device = resolve_device(o.device);
  const Dataset& data = cached_dataset(o.data, pixel_channels_for(o.model));
  const EvalInputs in = eval_inputs_for(o, data, device, checkpoint, SplitName::kTest, result.test_data);
  const RecallReport r = evaluate_inputs(in, o, device);
  result.done = true;
  result.recall = r.recall;
  result.radius = r.radius;
  result.num_queries = r.num_queries;
  if (r.precision_recall) {
    result.pr_auc = r.precision_recall->auc;
    result.recall_at_100p = r.precision_recall->recall_at_100p;
    result.pr_precision = r.precision_recall->precision;
    result.pr_recall = r.precision_recall->recall;
  }
  result.eval_seconds = seconds_since(start);
}

}  // namespace

ReproduceReport run_suite(const Suite& suite, const ReproduceOptions& options) {
  if (options.out.empty()) throw UserError("--out: expected the suite's output folder");
  const auto start = std::chrono::steady_clock::now();
  const DatasetSources sources = resolve_all_sources(suite, options);
  const fs::path out(options.out);
  fs::create_directories(out / "cells");
  ReproduceReport report;
  record_provenance(out.string(), {nullptr, {{"suite", suite.file}}, "cpu", "", nullptr});  // train/*/ record their own data
  Progress progress("reproduce " + suite.name, static_cast<int64_t>(suite.rows.size() * suite.columns.size()), "cells");
  for (const SuiteRow& row : suite.rows) {
    for (const SuiteColumn& column : suite.columns) {
      const SuiteCell cell = make_cell(suite, row, column, sources, out);
      if (fs::exists(cell.file)) {
        report.cells.push_back(read_cell_file(cell.file));
        progress.advance(1, cell.label() + " (done before)");
        continue;
      }
      CellResult result;
      result.row = row.name;
      result.column = column.name;
      result.test_data = cell.test.description;
      result.stand_in = cell.test.stand_in;
      result.simulated = cell.test.simulated;
      result.reason = unavailable_reason(cell);
      const SuiteRow* shortlist_row = nullptr;  // HVPR: the row whose model shortlists
      if (!row.shortlist.empty()) {
        shortlist_row = &*std::find_if(suite.rows.begin(), suite.rows.end(),
                                       [&](const SuiteRow& r) { return r.name == row.shortlist; });
        if (result.reason.empty()) result.reason = unavailable_reason(make_cell(suite, *shortlist_row, column, sources, out));
      }
      if (!result.reason.empty()) {
        report.cells.push_back(result);
        progress.advance(1, cell.label() + ": skipped");
        continue;
      }
      spdlog::info("cell {}: {}{}", cell.label(), cell.train ? "train on " + cell.train->description + ", " : "raw descriptors, ",
                   "test on " + cell.test.description);
      const std::string checkpoint = cell.train ? train_for_cell(suite, cell, options, out, result) : "";
      std::string shortlist;
      if (shortlist_row) {  // the shortlist row's model for this column, trained once for both rows
        const SuiteCell shortlist_cell = make_cell(suite, *shortlist_row, column, sources, out);
        CellResult ignored;
        shortlist = train_for_cell(suite, shortlist_cell, options, out, ignored);
      }
      evaluate_cell(suite, cell, options, checkpoint, shortlist, result);
      write_text_file(cell.file.string(), result.to_json().dump(2) + "\n");
      report.cells.push_back(result);
      ++report.cells_run;
      progress.advance(1, fmt::format("{}: R@1 {:.3f}", cell.label(), result.at(1)));
    }
  }
  progress.finish();
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace seqmatchnet
