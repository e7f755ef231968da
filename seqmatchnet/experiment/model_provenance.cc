#include "seqmatchnet/experiment/model_provenance.h"

#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/provenance/run_provenance.h"

namespace seqmatchnet {

namespace {

nlohmann::json parse_object(const std::string& text) {
  if (text.empty()) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  return j.is_object() ? j : nlohmann::json::object();
}

// {"1": 0.5, "5": 0.8} -> {1: 0.5, 5: 0.8}
std::map<int64_t, double> recall_map(const nlohmann::json& recall) {
  std::map<int64_t, double> out;
  if (!recall.is_object()) return out;
  for (const auto& [n, r] : recall.items()) {
    if (r.is_number()) out[std::stoll(n)] = r.get<double>();
  }
  return out;
}

}  // namespace

std::string training_results_json(const TrainReport& report) {
  nlohmann::json j = {{"best_epoch", report.best_epoch}};
  if (report.val) j["val"] = report.val->to_json();
  if (report.test) j["test"] = report.test->to_json();
  return j.dump();
}

void record_training_results(const std::string& run_dir, const TrainReport& report) {
  record_checkpoint_results((std::filesystem::path(run_dir) / "checkpoints" / "best.pt").string(),
                            training_results_json(report));
}

ExportProvenance export_provenance(const LoadedCheckpoint& checkpoint, const std::string& checkpoint_path) {
  const CheckpointState& s = checkpoint.state;
  const nlohmann::json training = parse_object(s.provenance_json);
  const nlohmann::json results = parse_object(s.results_json);
  ExportProvenance p;
  p.training_config = training.value("config_yaml", "");
  p.training_data = data_hashes(training);
  p.best_epoch = s.best_epoch;
  if (results.contains("val")) p.val_recall = recall_map(results["val"].value("recall", nlohmann::json()));
  if (results.contains("test")) p.test_recall = recall_map(results["test"].value("recall", nlohmann::json()));
  if (p.val_recall.empty()) {  // a last.pt, or a run that ended before its final evaluation
    const nlohmann::json history = nlohmann::json::parse(s.history_json.empty() ? "[]" : s.history_json, nullptr, false);
    for (const auto& entry : history.is_array() ? history : nlohmann::json::array()) {
      if (entry.value("epoch", int64_t{-1}) == s.epoch) p.val_recall = recall_map(entry.value("val", nlohmann::json()));
    }
  }
  nlohmann::json text;
  text["checkpoint"] = {{"path", std::filesystem::absolute(checkpoint_path).lexically_normal().string()},
                        {"sha256", sha256_file(checkpoint_path)},
                        {"epoch", s.epoch},
                        {"verified", checkpoint.integrity.verified}};
  text["run"] = training;
  text["results"] = results;
  p.provenance_json = text.dump();
  return p;
}

std::optional<double> config_eval_radius(const std::string& config_yaml) {
  if (config_yaml.empty()) return std::nullopt;
  try {
    const YAML::Node radius = YAML::Load(config_yaml)["data"]["radius"]["eval"];
    if (!radius || !radius.IsScalar()) return std::nullopt;
    return radius.as<double>();
  } catch (const YAML::Exception&) {
    return std::nullopt;  // not a config this build wrote: nothing known
  }
}

std::optional<double> checkpoint_eval_radius(const CheckpointState& state) {
  return config_eval_radius(parse_object(state.provenance_json).value("config_yaml", ""));
}

nlohmann::json model_origin_json(const std::string& checkpoint_path, const std::string& training_provenance,
                                 const nlohmann::json& run_provenance) {
  const nlohmann::json training = parse_object(training_provenance);
  const std::map<std::string, std::string> trained = data_hashes(training);
  const std::map<std::string, std::string> here = data_hashes(run_provenance);
  bool same = !training.empty();
  for (const auto& [file, digest] : trained) {
    const auto it = here.find(file);
    same = same && it != here.end() && it->second == digest;
  }
  if (same && trained.empty()) {  // synthetic: the same route when the simulator options agree
    same = training.contains("data") && run_provenance.contains("data") &&
           training["data"].value("synthetic", nlohmann::json()) == run_provenance["data"].value("synthetic", nlohmann::json());
  }
  return {{"checkpoint", checkpoint_path},
          {"trained_on", trained_on_line(training_provenance)},
          {"training_data", trained},
          {"same_data_as_this_run", same}};
}

}  // namespace seqmatchnet
