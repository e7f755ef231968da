#include "seqmatchnet/experiment/file_info.h"

#include <sys/stat.h>
#include <torch/script.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/common/zip_check.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/provenance/file_hasher.h"
#include "seqmatchnet/provenance/run_provenance.h"
#include "seqmatchnet/model/checkpoint.h"

namespace seqmatchnet {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json parse_or_empty(const std::string& text) {
  if (text.empty()) return json::object();
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  return j.is_object() ? j : json::object();
}

json read_json_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return json();
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? json() : j;
}

json recall_object(const std::map<int64_t, double>& m) {
  json j = json::object();
  for (const auto& [n, r] : m) j[std::to_string(n)] = r;
  return j;
}

// A file's identity: the path given, its size and SHA-256.
json file_identity(const std::string& path, const std::string& kind) {
  return {{"kind", kind}, {"file", path}, {"bytes", fs::file_size(path)}, {"sha256", sha256_file(path)}};
}

// The val / test Recall@N a checkpoint knows: its final results, else the val recall of its
// epoch in the history.
json checkpoint_results(const CheckpointState& s) {
  const json results = parse_or_empty(s.results_json);
  json out = json::object();
  for (const char* split : {"val", "test"}) {
    if (results.contains(split) && results[split].contains("recall")) out[split] = results[split]["recall"];
  }
  if (!out.contains("val")) {
    const json history = json::parse(s.history_json.empty() ? "[]" : s.history_json, nullptr, false);
    for (const auto& e : history.is_array() ? history : json::array()) {
      if (e.value("epoch", int64_t{-1}) == s.epoch && e.contains("val")) out["val"] = e["val"];
    }
  }
  return out;
}

json describe_checkpoint(const std::string& path) {
  const LoadedCheckpoint c = load_checkpoint(path);
  const CheckpointState& s = c.state;
  json j = file_identity(path, "checkpoint");
  j["format"] = c.integrity.format_version;
  j["checksum"] = c.integrity.verified ? "verified" : "none";
  j["checksum_entries"] = c.integrity.entries;
  j["model"] = {{"kind", choice_name(c.record.kind)}, {"in_dim", c.record.in_dim}, {"out_dim", c.record.out_dim},
                {"seq_len", s.seq_len},
                {"epoch", s.epoch},           {"best_epoch", s.best_epoch}, {"optimizer", s.optimizer},
                {"best_val_pr_auc", s.best_score}};
  j["trained_on"] = trained_on_line(s.provenance_json);
  j["training"] = parse_or_empty(s.provenance_json);
  j["results"] = checkpoint_results(s);
  return j;
}

json describe_export(const std::string& path) {
  const ExportSummary summary = inspect_export(path);
  const ExportMetadata& md = summary.metadata;
  const json provenance = parse_or_empty(md.provenance.provenance_json);
  const json training = provenance.contains("training") ? provenance["training"].value("run", json::object()) : json::object();
  json j = file_identity(path, "export");
  j["checksum"] = md.verified ? "verified" : "none";
  j["model"] = {{"kind", choice_name(summary.kind)}, {"in_dim", md.in_dim}, {"out_dim", md.out_dim}, {"seq_len", md.seq_len},
                {"best_epoch", md.provenance.best_epoch}};
  if (summary.kernel_size > 0) j["model"]["kernel_size"] = summary.kernel_size;
  j["seqmatchnet_version"] = md.seqmatchnet_version;
  j["git_commit"] = md.git_commit;
  j["checkpoint"] = provenance.contains("training") ? provenance["training"].value("checkpoint", json::object()) : json::object();
  const bool fixed = is_fixed_kind(summary.kind);
  j["trained_on"] = fixed ? "none: a fixed descriptor, nothing is trained"
                          : trained_on_line(training.empty() ? std::string() : training.dump());
  j["training"] = training;
  j["results"] = json::object();
  if (!md.provenance.val_recall.empty()) j["results"]["val"] = recall_object(md.provenance.val_recall);
  if (!md.provenance.test_recall.empty()) j["results"]["test"] = recall_object(md.provenance.test_recall);
  return j;
}

// unchanged | changed | missing: by size and modification time, without reading the file.
std::string input_status(const json& input) {
  struct stat st {};
  const std::string path = input.value("path", "");
  if (::stat(path.c_str(), &st) != 0) return "missing";
  const int64_t mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  const bool same = static_cast<uint64_t>(st.st_size) == input.value("bytes", uint64_t{0}) &&
                    iso8601_utc(mtime_ns) == input.value("modified", "");
  return same ? "unchanged" : "changed";
}

json metrics_results(const json& metrics) {
  json out = json::object();
  if (!metrics.is_object()) return out;
  for (const char* split : {"val", "test"}) {
    if (metrics.contains(split) && metrics[split].is_object() && metrics[split].contains("recall")) {
      out[split] = metrics[split]["recall"];
    }
  }
  if (metrics.contains("recall") && metrics.contains("split")) out[metrics["split"].get<std::string>()] = metrics["recall"];
  return out;
}

json describe_run_folder(const std::string& dir) {
  const fs::path d(dir);
  if (!fs::exists(d / "config.yaml") && !fs::exists(d / "metrics.json") && !fs::exists(d / "provenance.json")) {
    throw UserError(dir + ": not a seqmatchnet run folder (no config.yaml, metrics.json or provenance.json in it)");
  }
  const json provenance = read_json_file(d / "provenance.json");
  json j = {{"kind", "run folder"}, {"file", dir}};
  j["provenance"] = provenance.is_object() ? provenance : json::object();
  j["command"] = provenance.is_object() ? provenance.value("command_line", json::array()) : json::array();
  j["results"] = metrics_results(read_json_file(d / "metrics.json"));
  j["inputs"] = json::array();
  if (provenance.is_object()) {
    for (json input : provenance.value("inputs", json::array())) {
      input["status"] = input_status(input);
      j["inputs"].push_back(input);
    }
  }
  j["checkpoints"] = json::array();
  std::vector<fs::path> files;
  if (fs::is_directory(d / "checkpoints")) {
    for (const auto& e : fs::directory_iterator(d / "checkpoints")) {
      if (e.path().extension() == ".pt") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    json c = {{"file", f.string()}};
    try {
      const LoadedCheckpoint loaded = load_checkpoint(f.string());
      c["epoch"] = loaded.state.epoch;
      c["checksum"] = loaded.integrity.verified ? "verified" : "none";
    } catch (const UserError& e) {
      c["checksum"] = std::string("damaged: ") + e.what();
      if (!j.contains("damaged")) j["damaged"] = e.what();
    }
    j["checkpoints"].push_back(c);
  }
  return j;
}

// ---- text ----------------------------------------------------------------------------------

std::string recall_line(const json& recall) {
  std::vector<std::pair<int64_t, double>> values;
  for (const auto& [n, r] : recall.items()) {
    if (r.is_number()) values.emplace_back(std::stoll(n), r.get<double>());
  }
  std::sort(values.begin(), values.end());
  std::string out;
  for (size_t i = 0; i < values.size() && i < 4; ++i) out += fmt::format("{}R@{} {:.3f}", i ? " " : "", values[i].first, values[i].second);
  return out;
}

std::string results_line(const json& results) {
  std::vector<std::string> parts;
  for (const char* split : {"train", "val", "test"}) {  // in the order a run computes them
    if (results.contains(split)) parts.push_back(std::string(split) + " " + recall_line(results[split]));
  }
  return parts.empty() ? "not recorded" : fmt::format("{}", fmt::join(parts, "; "));
}

std::string bytes_text(uint64_t bytes) {
  if (bytes >= 1000000000) return fmt::format("{:.1f} GB", static_cast<double>(bytes) / 1e9);
  if (bytes >= 1000000) return fmt::format("{:.1f} MB", static_cast<double>(bytes) / 1e6);
  if (bytes >= 1000) return fmt::format("{:.1f} kB", static_cast<double>(bytes) / 1e3);
  return fmt::format("{} B", bytes);
}

std::string ranges_text(const json& r) {
  if (!r.is_array() || r.empty()) return "all";
  if (r.size() == 2) return fmt::format("[{}, {})", r[0].get<int64_t>(), r[1].get<int64_t>());
  return fmt::format("{} ranges in [{}, {})", r.size() / 2, r[0].get<int64_t>(), r[r.size() - 1].get<int64_t>());
}

std::string splits_line(const json& splits) {
  std::vector<std::string> parts;
  for (const char* name : {"train", "val", "test"}) {
    if (!splits.contains(name)) continue;
    const json& s = splits[name];
    if (s.value("reference", json::array()).empty()) {
      parts.push_back(std::string(name) + (std::string(name) == "train" ? " whole traversals" : " unset"));
    } else {
      parts.push_back(fmt::format("{} ref {} query {}", name, ranges_text(s["reference"]), ranges_text(s["query"])));
    }
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

std::string command_text(const json& command_line) {
  std::vector<std::string> words;
  for (const auto& w : command_line) words.push_back(w.get<std::string>());
  return words.empty() ? "unknown" : fmt::format("{}", fmt::join(words, " "));
}

std::string software_text(const json& provenance) {
  const json s = provenance.value("software", json::object()).value("seqmatchnet", json::object());
  if (s.empty()) return "seqmatchnet unknown";
  const std::string commit = s.value("git_commit", "unknown");
  return fmt::format("seqmatchnet {} (git {}{})", s.value("version", "?"), commit == "unknown" ? commit : commit.substr(0, 12),
                     s.value("git_tree", "") == "dirty" ? ", dirty" : "");
}

// "trained:" and "data:" lines of a training provenance.
void training_lines(std::ostringstream& out, const json& training, const std::string& trained_on) {
  if (training.empty()) {
    out << "  data:      " << trained_on << "\n";
    return;
  }
  out << fmt::format("  trained:   {} on {} with {}: {}\n", training.value("started_at", "?"),
                     training.value("machine", json::object()).value("hostname", "?"), software_text(training),
                     command_text(training.value("command_line", json::array())));
  out << "  data:      " << trained_on << "\n";
  for (const auto& f : training.value("inputs", json::array())) {
    if (f.value("role", "").rfind("data.", 0) != 0) continue;
    out << fmt::format("             {}  {}  sha256 {}\n", f.value("path", ""), bytes_text(f.value("bytes", uint64_t{0})),
                       f.value("sha256", "").substr(0, 16));
  }
  if (training.contains("data") && training["data"].contains("splits")) {
    out << "  splits:    " << splits_line(training["data"]["splits"]) << "\n";
  }
}

std::string checksum_text(const json& d) {
  const std::string c = d.value("checksum", "none");
  if (c == "verified") {
    return d.contains("checksum_entries") ? fmt::format("checksums verified ({} entries)", d["checksum_entries"].get<int64_t>())
                                          : "checksums verified";
  }
  return c == "none" ? "no checksums (written before seqmatchnet had them; cannot be verified)" : c;
}

std::string format_model_file(const json& d) {
  std::ostringstream out;
  const json& m = d["model"];
  const bool checkpoint = d["kind"] == "checkpoint";
  out << fmt::format("{}: seqmatchnet {}{}, {}\n", d["file"].get<std::string>(),
                     checkpoint ? "checkpoint" : "TorchScript export",
                     checkpoint ? fmt::format(" (format {})", d["format"].get<int64_t>()) : "", checksum_text(d));
  if (checkpoint) {
    out << fmt::format("  model:     {} -> {} dims, sequence length {}, epoch {} (best {}), {} optimiser state\n",
                       m["in_dim"].get<int64_t>(), m["out_dim"].get<int64_t>(), m["seq_len"].get<int64_t>(),
                       m["epoch"].get<int64_t>(), m["best_epoch"].get<int64_t>(), m["optimizer"].get<std::string>());
  } else {
    const std::string kind = m.value("kind", "transform");
    out << fmt::format("  model:     {}{}, {} -> {} dims, sequence length {}, exported by seqmatchnet {}\n", kind,
                       m.contains("kernel_size") ? fmt::format(" (kernel {})", m["kernel_size"].get<int64_t>()) : "",
                       m["in_dim"].get<int64_t>(), m["out_dim"].get<int64_t>(), m["seq_len"].get<int64_t>(),
                       d.value("seqmatchnet_version", "?"));
    const json& c = d["checkpoint"];
    if (!c.empty()) {
      out << fmt::format("  from:      {} (epoch {}, sha256 {})\n", c.value("path", "?"), c.value("epoch", int64_t{0}),
                         c.value("sha256", "").substr(0, 16));
    }
  }
  training_lines(out, d["training"], d["trained_on"].get<std::string>());
  out << "  recall:    " << results_line(d["results"]) << "\n";
  out << fmt::format("  file:      {}, sha256 {}\n", bytes_text(d["bytes"].get<uint64_t>()), d["sha256"].get<std::string>());
  return out.str();
}

std::string format_run_folder(const json& d) {
  std::ostringstream out;
  const json& p = d["provenance"];
  const json& command = d["command"];
  const std::string what = command.size() > 1 ? command[1].get<std::string>() : "unknown command";
  out << fmt::format("{}: seqmatchnet run folder ({})\n", d["file"].get<std::string>(), what);
  if (!p.empty()) {
    out << fmt::format("  command:   {}\n", command_text(command));
    out << fmt::format("  run:       {} on {} ({} threads, {}), {}\n", p.value("started_at", "?"),
                       p["machine"].value("hostname", "?"), p["machine"].value("threads", int64_t{0}),
                       p["machine"].value("device", "?"), software_text(p));
    if (p.contains("data")) {
      const json& data = p["data"];
      out << "  data:      " << data.value("source", "?");
      if (data.contains("synthetic")) out << fmt::format(" (simulator seed {})", data["synthetic"].value("seed", int64_t{0}));
      if (data.contains("seqnet_release")) out << " " << data["seqnet_release"].value("dataset", "?");
      out << "\n";
      if (data.contains("splits")) out << "  splits:    " << splits_line(data["splits"]) << "\n";
    }
  } else {
    out << "  provenance: none recorded (a run of a seqmatchnet without provenance.json)\n";
  }
  for (const auto& f : d["inputs"]) {
    out << fmt::format("  input:     {} {} ({}, sha256 {}, {})\n", f.value("role", "?"), f.value("path", "?"),
                       bytes_text(f.value("bytes", uint64_t{0})), f.value("sha256", "").substr(0, 16),
                       f.value("status", "?"));
  }
  out << "  recall:    " << results_line(d["results"]) << "\n";
  for (const auto& c : d["checkpoints"]) {
    out << fmt::format("  checkpoint: {}{}: {}\n", c["file"].get<std::string>(),
                       c.contains("epoch") ? fmt::format(" (epoch {})", c["epoch"].get<int64_t>()) : "",
                       c["checksum"].get<std::string>());
  }
  return out.str();
}

}  // namespace

json file_info(const std::string& path) {
  if (fs::is_directory(path)) return describe_run_folder(path);
  if (!fs::is_regular_file(path)) throw UserError(path + ": not found");
  require_sound_zip(path, "a seqmatchnet checkpoint or export");  // before LibTorch parses it
  torch::jit::Module peek;
  try {
    peek = torch::jit::load(path, torch::kCPU);
  } catch (const std::exception&) {
    // Neither a checkpoint nor an export reads; load_checkpoint words why.
    load_checkpoint(path);
    throw UserError(path + ": not a seqmatchnet checkpoint or export");
  }
  if (peek.hasattr("seqmatchnet_checkpoint")) return describe_checkpoint(path);
  if (is_seqmatchnet_export(peek)) return describe_export(path);
  throw UserError(path + ": not a seqmatchnet checkpoint or export (a LibTorch file of another program)");
}

std::string format_file_info(const json& d) {
  return d["kind"] == "run folder" ? format_run_folder(d) : format_model_file(d);
}

}  // namespace seqmatchnet
