#include "seqmatchnet/reproduce/runner.h"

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
#include "seqmatchnet/config/experiment.h"
#include "seqmatchnet/config/yaml_reader.h"
#include "seqmatchnet/data/release_dataset.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/figures/distance_profile.h"
#include "seqmatchnet/provenance/model_provenance.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/train/checkpoint.h"
#include "seqmatchnet/train/trainer.h"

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
  if (!data || !data["source"] || data["source"].as<std::string>() != "files") return files;
  for (const char* traversal : {"reference", "query"}) {
    for (const char* key : {"descriptors", "positions", "seq_bounds"}) {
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
// cells on the same data.
struct LoadedData {
  DataOptions options;  // resolved (a release fills splits and radii)
  Dataset data;
};

const LoadedData& cached_dataset(const DataOptions& options) {
  static std::map<std::string, std::unique_ptr<LoadedData>> cache;
  YAML::Emitter key;
  key << YamlWriter::write(options);
  auto& slot = cache[key.c_str()];
  if (!slot) {
    auto loaded = std::make_unique<LoadedData>();
    loaded->options = options;
    loaded->data = load_dataset(loaded->options);
    slot = std::move(loaded);
  }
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
  const LoadedData& loaded = cached_dataset(o.data);
  const bool resume = fs::exists(fs::path(dir) / "checkpoints" / "last.pt");
  o.data = loaded.options;
  RunFolder run(dir);
  run.write_config(resolved_config_yaml(o));
  // One hash cache for the suite (out/.hash-cache.json): its runs share datasets.
  const std::string suite_cache = (fs::path(dir).parent_path().parent_path() / ".hash-cache.json").string();
  const nlohmann::json provenance = record_run_provenance(run, {&o.data, {}, device.str(), suite_cache});
  TrainerInputs inputs = trainer_inputs(o, loaded.data, device, dir, resume);
  inputs.provenance_json = training_provenance_json(provenance, resolved_config_yaml(o));
  const TrainReport report = train_model(inputs);
  record_training_results(dir, report);
  nlohmann::json metrics = report.to_json();
  metrics["seconds"] = seconds_since(start);
  // The paper's Figure 2 for this run: query-negative distance profiles of single-frame and
  // sequence mining under the trained model, on the training dataset's test split.
  const SplitData split = *select_split(loaded.data, loaded.options, "test", /*whole_if_unset=*/true, o.train.seq_len);
  SeqMatchTransform model = load_checkpoint((fs::path(dir) / "checkpoints" / "best.pt").string()).model;
  model->to(device);
  model->eval();
  DistanceProfileOptions profile_options;
  profile_options.seq_len = o.train.seq_len;
  profile_options.negative_radius = loaded.options.radius.train_negative;
  const DistanceProfile profile = distance_profile(model, split, profile_options, device);
  write_distance_profile((fs::path(dir) / "distance_profile.png").string(), profile,
                         fmt::format("{}: {} loss, {} mining", fs::path(dir).filename().string(), o.train.loss,
                                     o.train.mining));
  metrics["distance_profile"] = {{"offsets", profile.offsets}, {"single", profile.single}, {"sequence", profile.sequence}};
  run.write_metrics(metrics);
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

// One field list for both directions of a cell file.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(CellResult, row, column, done, reason, test_data, train_data, stand_in, recall,
                                   radius, num_queries, train_seconds, eval_seconds)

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

ReproduceReport run_suite(const Suite& suite, const ReproduceOptions& options) {
  if (options.out.empty()) throw UserError("--out: expected the suite's output folder");
  const auto start = std::chrono::steady_clock::now();
  ReproduceReport report;
  std::map<std::string, DatasetSource> sources;
  const auto source = [&](const std::string& key) -> const DatasetSource& {
    auto it = sources.find(key);
    if (it == sources.end()) it = sources.emplace(key, resolve_dataset_source(suite, key, options)).first;
    return it->second;
  };
  // Every dataset's source first, so that a bad suite or stand-in leaves no output folder behind.
  for (const SuiteRow& row : suite.rows) {
    for (const SuiteColumn& column : suite.columns) {
      source(column.test);
      if (!row.train_dataset(column.test).empty()) source(row.train_dataset(column.test));
    }
  }
  const fs::path out(options.out);
  fs::create_directories(out / "cells");
  record_provenance(out.string(), {nullptr, {{"suite", suite.file}}, "cpu", ""});  // train/*/ record their own data
  const int64_t total = static_cast<int64_t>(suite.rows.size() * suite.columns.size());
  Progress progress("reproduce " + suite.name, total, "cells");
  const std::vector<std::string> full_recall = recall_at_1_to_100();
  for (const SuiteRow& row : suite.rows) {
    for (const SuiteColumn& column : suite.columns) {
      CellResult cell;
      cell.row = row.name;
      cell.column = column.name;
      const fs::path cell_file = out / "cells" / (slug(row.name) + "__" + slug(column.name) + ".json");
      const std::string what = suite.file + ": cell '" + row.name + "' / '" + column.name + "'";
      if (fs::exists(cell_file)) {
        std::ifstream in(cell_file);
        report.cells.push_back(CellResult::from_json(nlohmann::json::parse(in)));
        progress.advance(1, row.name + " / " + column.name + " (done before)");
        continue;
      }
      const std::string train_key = row.train_dataset(column.test);
      const DatasetSource& test = source(column.test);
      const DatasetSource* train = train_key.empty() ? nullptr : &source(train_key);
      cell.test_data = test.description;
      cell.stand_in = test.stand_in;
      if (!test.available || (train && !train->available)) {
        cell.reason = !test.available ? test.reason : train->reason;
        report.cells.push_back(cell);
        progress.advance(1, row.name + " / " + column.name + ": skipped");
        continue;
      }
      spdlog::info("cell {} / {}: {}{}", row.name, column.name,
                   train ? "train on " + train->description + ", " : "raw descriptors, ", "test on " + test.description);
      std::string checkpoint;
      if (train) {
        cell.train_data = train->description;
        const std::vector<std::string> setup = concat({&suite.base, &train->assignments, &row.set, &column.set, &options.overrides});
        std::string joined;
        for (const auto& a : setup) joined += a + "\n";
        const fs::path dir = out / "train" / (train_key + "-" + stable_hash(joined));
        std::vector<std::string> named = setup;
        named.push_back("name=" + suite.name + "-" + dir.filename().string());
        cell.train_seconds = train_cell(named, dir.string(), what);
        checkpoint = (dir / "checkpoints" / "best.pt").string();
      }
      const auto eval_start = std::chrono::steady_clock::now();
      ExperimentOptions o = experiment_from_assignments(
          concat({&suite.base, &test.assignments, &row.set, &column.set, &options.overrides, &full_recall}), what);
      const torch::Device device = resolve_device(o.device);
      const LoadedData& loaded = cached_dataset(o.data);
      SeqMatchTransform model{nullptr};
      if (!checkpoint.empty()) {
        model = load_checkpoint(checkpoint).model;
        require_input_dim(checkpoint, model->in_dim(), cell.test_data, loaded.data.reference.dim());
        model->to(device);
        model->eval();
      }
      const SplitData split = *select_split(loaded.data, loaded.options, "test", /*whole_if_unset=*/true, o.eval.seq_len);
      const RecallReport r = evaluate(model, split, o.eval, loaded.options.radius.eval, device);
      cell.done = true;
      cell.recall = r.recall;
      cell.radius = r.radius;
      cell.num_queries = r.num_queries;
      cell.eval_seconds = seconds_since(eval_start);
      write_text_file(cell_file.string(), cell.to_json().dump(2) + "\n");
      report.cells.push_back(cell);
      ++report.cells_run;
      progress.advance(1, fmt::format("{} / {}: R@1 {:.3f}", row.name, column.name, cell.at(1)));
    }
  }
  progress.finish();
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace seqmatchnet
