#include "seqmatchnet/report/run_report.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/plot/line_plot.h"
#include "seqmatchnet/report/html_page.h"

namespace seqmatchnet {
namespace report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::optional<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json read_json(const fs::path& path, bool required) {
  const std::optional<std::string> text = read_text(path);
  if (!text) {
    if (required) throw UserError(path.string() + ": not found (a report needs the run's metrics.json)");
    return nullptr;
  }
  try {
    return json::parse(*text);
  } catch (const json::exception& e) {
    if (required) throw UserError(path.string() + ": not JSON (" + std::string(e.what()) + ")");
    return nullptr;
  }
}

RunKind kind_of(const json& metrics, const fs::path& file) {
  if (metrics.is_object() && metrics.contains("history")) return RunKind::kTrain;
  if (metrics.is_object() && metrics.contains("distance_profile")) return RunKind::kFigures;
  if (metrics.is_object() && metrics.contains("recall")) return RunKind::kEval;
  throw UserError(file.string() + ": not the metrics of a train, eval or figures run (expected history, recall or "
                                  "distance_profile)");
}

const char* kind_name(RunKind k) { return k == RunKind::kTrain ? "train" : k == RunKind::kEval ? "eval" : "figures"; }

std::string number(const json& v, const char* format = "{:.3f}") {
  if (v.is_number()) return fmt::format(fmt::runtime(format), v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return "-";
}

// The N of a report's "recall" object ({"1": r, "5": r, ...}), ascending.
std::vector<std::string> recall_keys(const json& recall) {
  std::vector<std::string> keys;
  for (auto it = recall.begin(); it != recall.end(); ++it) keys.push_back(it.key());
  std::sort(keys.begin(), keys.end(), [](const std::string& a, const std::string& b) { return std::stod(a) < std::stod(b); });
  return keys;
}

// A temporary folder for the figures the page draws itself; removed with the object.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "seqmatchnet-report-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw UserError(pattern + ": cannot create a temporary folder for the report");
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// One row of a results table: the N columns, then PR-AUC and recall at 100 % precision.
std::vector<std::string> result_row(const std::string& name, json r, const std::vector<std::string>& keys) {
  std::vector<std::string> row{name};
  for (const std::string& k : keys) row.push_back(r["recall"].contains(k) ? number(r["recall"][k]) : "-");
  json pr = r.value("precision_recall", json());
  row.push_back(pr.is_object() ? number(pr["auc"]) : "-");
  row.push_back(pr.is_object() ? number(pr["recall_at_100p"]) : "-");
  return row;
}

std::vector<std::string> result_header(const std::vector<std::string>& keys) {
  std::vector<std::string> header{"method"};
  for (const std::string& k : keys) header.push_back("R@" + k);
  header.push_back("PR-AUC");
  header.push_back("R at 100% precision");
  return header;
}

// A precision-recall plot of the named evaluations that carry a curve; false when none does.
bool draw_pr_curves(const std::string& path, const std::vector<std::pair<std::string, json>>& evaluations,
                    const std::string& title) {
  std::vector<plot::Series> series;
  for (auto [name, r] : evaluations) {  // copies: operator[] of a missing key is null, not undefined
    if (!r.is_object() || !r.contains("precision_recall")) continue;
    json pr = r["precision_recall"];
    json curve = pr["curve"];
    if (!curve.is_object() || !curve["recall"].is_array() || curve["recall"].empty() || !pr["auc"].is_number()) continue;
    series.push_back({fmt::format("{} (AUC {:.3f})", name, pr["auc"].get<double>()),
                      curve["recall"].get<std::vector<double>>(), curve["precision"].get<std::vector<double>>()});
  }
  if (series.empty()) return false;
  plot::LinePlotOptions o;
  o.title = title;
  o.x_label = "recall";
  o.y_label = "precision";
  o.y_range = {{0.0, 1.02}};
  o.size = {900, 520};
  plot::write_line_plot(path, series, o);
  return true;
}

void add_training_section(HtmlPage& page, json metrics, const ScratchFolder& scratch) {
  json history = metrics["history"];
  if (!history.is_array() || history.empty()) return;
  page.heading("Training");
  std::vector<double> epoch, loss;
  std::map<std::string, std::vector<double>> val;  // R@N per epoch, for the N every epoch has
  for (json h : history) {
    epoch.push_back(h.value("epoch", 0.0));
    loss.push_back(h.value("loss", 0.0));
  }
  const bool has_val = history[0].contains("val");
  std::vector<std::string> val_keys = has_val ? recall_keys(history[0]["val"]) : std::vector<std::string>{};
  if (val_keys.size() > 3) val_keys.resize(3);
  for (json h : history)
    for (const std::string& k : val_keys) val[k].push_back(h.contains("val") ? h["val"].value(k, 0.0) : 0.0);

  plot::LinePlotOptions o;
  o.title = "Training loss per epoch";
  o.x_label = "epoch";
  o.y_label = "mean triplet loss";
  o.size = {900, 380};
  o.legend = false;
  const std::string loss_png = scratch.file("loss.png");
  plot::write_line_plot(loss_png, {{"loss", epoch, loss}}, o);
  page.image_file(loss_png, "Mean triplet loss (Eq. 2) of each epoch's steps.");
  if (!val.empty()) {
    std::vector<plot::Series> series;
    for (const std::string& k : val_keys) series.push_back({"R@" + k, epoch, val[k]});
    o.title = "Validation recall per epoch";
    o.y_label = "recall";
    o.y_range = {{0.0, 1.0}};
    o.legend = true;
    const std::string val_png = scratch.file("val.png");
    plot::write_line_plot(val_png, series, o);
    page.image_file(val_png, "Recall@N on the validation split after each epoch; the best epoch's checkpoint is best.pt.");
  }
  std::vector<std::string> header{"epoch", "loss", "learning rate", "triplets", "skipped"};
  for (const std::string& k : val_keys) header.push_back("val R@" + k);
  header.push_back("seconds");
  std::vector<std::vector<std::string>> rows;
  for (json h : history) {
    std::vector<std::string> row{number(h["epoch"], "{:.0f}"), number(h["loss"], "{:.4f}"), number(h["lr"], "{:.2g}"),
                                 number(h["triplets"], "{:.0f}"), number(h["skipped"], "{:.0f}")};
    for (const std::string& k : val_keys) row.push_back(h.contains("val") ? number(h["val"][k]) : "-");
    row.push_back(number(h["seconds"], "{:.1f}"));
    rows.push_back(row);
  }
  page.table(header, rows);
}

void add_train_results(HtmlPage& page, json metrics, const ScratchFolder& scratch) {
  json trained = metrics.contains("test") ? metrics["test"] : metrics.value("val", json());
  if (!trained.is_object()) return;
  json baseline = metrics.value("raw_baseline", json::object());
  const std::vector<std::string> keys = recall_keys(trained["recall"]);
  const int64_t L = trained.value("seq_len", int64_t{0});
  std::vector<std::pair<std::string, json>> evaluations;
  if (baseline.contains("single_frame")) evaluations.push_back({"raw, single frame (L=1)", baseline["single_frame"]});
  if (baseline.contains("sequence"))
    evaluations.push_back({fmt::format("raw, sequence matching (L={})", baseline["sequence"].value("seq_len", L)),
                           baseline["sequence"]});
  evaluations.push_back({fmt::format("trained, sequence matching (L={})", L), trained});
  page.heading("Results");
  page.paragraph(fmt::format("{} split: {} queries, a match within {} of the query's position is correct. Best "
                             "epoch {} of {}; {:.1f} s per epoch.",
                             trained.value("split", std::string("test")), trained.value("num_queries", int64_t{0}),
                             number(trained["radius"], "{:g}"), number(metrics["best"]["epoch"], "{:.0f}"),
                             metrics["history"].size(), metrics.value("seconds_per_epoch", 0.0)));
  std::vector<std::vector<std::string>> rows;
  for (const auto& [name, r] : evaluations) rows.push_back(result_row(name, r, keys));
  page.table(result_header(keys), rows);
  const std::string pr_png = scratch.file("pr.png");
  if (draw_pr_curves(pr_png, evaluations, "Precision-recall of accepting the best match"))
    page.image_file(pr_png, "Precision-recall of accepting each query's best match in order of its confidence "
                            "(SeqSLAM's uniqueness ratio).");
}

void add_eval_results(HtmlPage& page, json metrics, const ScratchFolder& scratch) {
  const std::vector<std::string> keys = recall_keys(metrics["recall"]);
  page.heading("Results");
  const std::string what = metrics["checkpoint"].is_string() ? "checkpoint " + metrics["checkpoint"].get<std::string>()
                                                             : std::string("raw descriptors");
  page.paragraph(fmt::format("{} on the {} split at L = {}: {} queries, a match within {} of the query's position "
                             "is correct.",
                             what, metrics.value("split", std::string("?")), number(metrics["seq_len"], "{:.0f}"),
                             metrics.value("num_queries", int64_t{0}), number(metrics["radius"], "{:g}")));
  page.table(result_header(keys), {result_row(what, metrics, keys)});
  json by_radius = metrics.value("recall_at_radius", json::object());
  if (by_radius.is_object() && by_radius.size() > 1) {
    page.subheading("Recall at other radii");
    std::vector<std::string> header{"radius"};
    for (const std::string& k : keys) header.push_back("R@" + k);
    std::vector<std::vector<std::string>> rows;
    for (const std::string& radius : recall_keys(by_radius)) {
      std::vector<std::string> row{radius};
      for (const std::string& k : keys) row.push_back(number(by_radius[radius].value(k, json())));
      rows.push_back(row);
    }
    page.table(header, rows);
  }
  const std::string pr_png = scratch.file("pr.png");
  if (draw_pr_curves(pr_png, {{what, metrics}}, "Precision-recall of accepting the best match"))
    page.image_file(pr_png, "Precision-recall of accepting each query's best match in order of its confidence.");
  if (metrics.contains("retrieval") && metrics["retrieval"].is_object()) {
    page.subheading("Retrieval");
    std::vector<std::pair<std::string, std::string>> facts;
    for (auto it = metrics["retrieval"].begin(); it != metrics["retrieval"].end(); ++it)
      facts.push_back({it.key(), it.value().is_string() ? it.value().get<std::string>() : it.value().dump()});
    page.facts(facts);
  }
  if (metrics.contains("model") && metrics["model"].is_object() && metrics["model"].contains("trained_on"))
    page.paragraph("The model was trained on " + metrics["model"]["trained_on"].get<std::string>() + ".");
}

// What the figures of `figures` and of reproduce's training runs show, by file name.
std::string caption_of(const std::string& name) {
  static const std::map<std::string, std::string> known = {
      {"distance_profile", "The paper's Figure 2: mean single-frame distance of the hardest negatives at each "
                           "position of the sequence, mined by single-frame (V-shaped) and by sequence distance (flat)."},
      {"distance_matrix", "Single-frame (left) and sequence (right) distance matrices; dots: ground truth, crosses: "
                          "each query's best match."},
      {"recall_at_n", "Recall@N, N = 1..100."},
      {"pr_curve", "Precision-recall of accepting the best match by its confidence."},
      {"matches", "Query frames beside the reference frame each was matched to: green correct, red wrong."}};
  const std::string stem = fs::path(name).stem().string();
  for (const auto& [prefix, text] : known)
    if (stem.rfind(prefix, 0) == 0) return name + ": " + text;
  return name;
}

}  // namespace

void add_folder_figures(HtmlPage& page, const std::string& dir_name) {
  const fs::path dir(dir_name);
  std::vector<fs::path> images;
  for (const fs::path& folder : {dir, dir / "figures"}) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string ext = entry.path().extension().string();
      if (entry.is_regular_file() && (ext == ".png" || ext == ".svg")) images.push_back(entry.path());
    }
  }
  if (images.empty()) return;
  std::sort(images.begin(), images.end());
  page.heading("Figures");
  for (const fs::path& image : images) page.image_file(image.string(), caption_of(fs::relative(image, dir).string()));
}

namespace {

std::string short_hash(const json& v) {
  return v.is_string() && v.get<std::string>().size() > 16 ? v.get<std::string>().substr(0, 16) + "…" : number(v);
}

}  // namespace

void add_provenance(HtmlPage& page, const json& given) {
  json provenance = given;  // a copy: operator[] of a key an older file lacks reads as null
  if (!provenance.is_object()) return;
  page.heading("Provenance");
  std::vector<std::pair<std::string, std::string>> facts;
  const auto add = [&](const std::string& key, const json& v) {
    if (!v.is_null()) facts.push_back({key, v.is_string() ? v.get<std::string>() : v.dump()});
  };
  std::string command;
  for (const json& word : provenance.value("command_line", json::array()))
    if (word.is_string()) command += (command.empty() ? "" : " ") + word.get<std::string>();
  add("command", command);
  add("started at", provenance.value("started_at", json()));
  json software = provenance.value("software", json::object());
  if (software.contains("seqmatchnet"))
    add("seqmatchnet", software["seqmatchnet"].value("version", std::string()) + " (git " +
                           software["seqmatchnet"].value("git_commit", std::string("unknown")).substr(0, 12) + ", " +
                           software["seqmatchnet"].value("git_tree", std::string("unknown")) + ")");
  add("LibTorch", software.value("libtorch", json()));
  add("BLAS", software.value("blas", json()));
  json machine = provenance.value("machine", json::object());
  add("machine", machine.value("hostname", std::string()) + ": " + machine.value("cpu", std::string()) + ", " +
                     number(machine.value("cores", json()), "{:.0f}") + " cores, " +
                     fmt::format("{:.1f} GiB", machine.value("memory_bytes", 0.0) / (1024.0 * 1024 * 1024)));
  add("device, threads", machine.value("device", std::string()) + ", " + number(machine.value("threads", json()), "{:.0f}"));
  if (provenance.contains("data")) add("data", provenance["data"].value("source", std::string()));
  page.facts(facts);
  if (provenance.contains("inputs") && !provenance["inputs"].empty()) {
    std::vector<std::vector<std::string>> rows;
    for (json f : provenance["inputs"])
      rows.push_back({f.value("role", std::string()), f.value("path", std::string()), number(f.value("bytes", json()), "{:.0f}"),
                      short_hash(f.value("sha256", json()))});
    page.table({"input", "path", "bytes", "SHA-256"}, rows);
  }
  page.preformatted(provenance.dump(2), "provenance.json");
}

namespace {

// The last `n` lines of `text`.
std::string last_lines(const std::string& text, size_t n) {
  size_t pos = text.size(), lines = 0;
  if (pos > 0 && text[pos - 1] == '\n') --pos;  // the final newline ends the last line
  while (pos > 0) {
    if (text[pos - 1] == '\n' && ++lines == n) break;
    --pos;
  }
  return text.substr(pos);
}

std::string page_of(const std::string& dir_name) {
  const fs::path dir(dir_name);
  const json metrics = read_json(dir / "metrics.json", true);
  const RunKind kind = kind_of(metrics, dir / "metrics.json");
  const std::optional<std::string> config = read_text(dir / "config.yaml");
  std::string name = dir.filename().string();
  if (config) {
    try {
      const YAML::Node root = YAML::Load(*config);
      if (root.IsMap() && root["name"] && root["name"].IsScalar()) name = root["name"].as<std::string>();
    } catch (const YAML::Exception&) {
      // The page still shows the file as it is, below.
    }
  }
  HtmlPage page(name + ": " + kind_name(kind), fs::absolute(dir).lexically_normal().string());
  ScratchFolder scratch;
  if (kind == RunKind::kTrain) {
    add_train_results(page, metrics, scratch);
    add_training_section(page, metrics, scratch);
  }
  if (kind == RunKind::kEval) add_eval_results(page, metrics, scratch);
  add_folder_figures(page, dir.string());
  if (config) {
    page.heading("Configuration");
    page.preformatted(*config, "config.yaml (every key, defaults included)");
  }
  const json provenance = read_json(dir / "provenance.json", false);
  add_provenance(page, provenance.is_object() ? provenance : metrics.value("provenance", json()));
  if (const std::optional<std::string> log = read_text(dir / "log.txt")) {
    page.heading("Log");
    page.preformatted(last_lines(*log, 60), "log.txt (last 60 lines)");
  }
  return page.html();
}

}  // namespace

std::string run_report_html(const std::string& dir) {
  try {
    return page_of(dir);
  } catch (const json::exception& e) {  // a value of another type than this build writes
    throw UserError((fs::path(dir) / "metrics.json").string() + ": not the metrics this build writes (" + e.what() + ")");
  }
}

std::string write_run_report(const std::string& dir) {
  const std::string path = (fs::path(dir) / "report.html").string();
  write_text_file(path, run_report_html(dir));
  return path;
}

}  // namespace report
}  // namespace seqmatchnet
