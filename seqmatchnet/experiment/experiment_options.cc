#include "seqmatchnet/experiment/experiment_options.h"

#include <sstream>

#include "seqmatchnet/config/yaml_reader.h"

namespace seqmatchnet {

void ExperimentOptions::check() const {
  require(!name.empty(), "", "name", "a non-empty run name");
  require(seed >= 0, "", "seed", "an integer >= 0, got " + std::to_string(seed));
  require(device == "cpu" || device.rfind("cuda", 0) == 0, "", "device", "cpu or cuda, got '" + device + "'");
  require(threads >= 0, "", "threads", "an integer >= 0 (0 = every core), got " + std::to_string(threads));
  data.check("data");
  model.check("model");
  match.check("match");
  train.check("train");
  eval.check("eval");
  require(is_image_kind(model.kind) || !train.augment.enabled(), "train", "augment",
          "all zero for model.kind " + choice_name(model.kind) + " (only an image model's frames are augmented)");
  // A SeqNet's kernel has to fit in the windows it trains on (Conv1d without padding).
  require(model.kind != ModelKind::kSeqNet || model.kernel_size <= train.seq_len, "model", "kernel_size",
          "at most train.seq_len (" + std::to_string(train.seq_len) + ") for model.kind seqnet, got " +
              std::to_string(model.kernel_size));
}

namespace {

ExperimentOptions read_experiment(const YAML::Node& root, const std::string& what) {
  ExperimentOptions options;
  try {
    YamlReader::read(root, "", options);
  } catch (const YAML::Exception& e) {
    throw UserError(what + ": " + e.msg);
  }
  options.check();
  return options;
}

}  // namespace

ExperimentOptions load_experiment(const std::string& path, const std::vector<std::string>& overrides) {
  YAML::Node root = load_yaml_file(path);
  for (const auto& assignment : overrides) apply_override(root, assignment);
  return read_experiment(root, path);
}

ExperimentOptions experiment_from_assignments(const std::vector<std::string>& assignments, const std::string& what) {
  YAML::Node root(YAML::NodeType::Map);
  for (const auto& assignment : assignments) apply_override(root, assignment);
  return read_experiment(root, what);
}

namespace {

// The entries of the mapping `node` that differ from `defaults`' (recursively for mappings);
// a mapping of nothing changed gives an undefined node.
YAML::Node changed_entries(const YAML::Node& node, const YAML::Node& defaults) {
  if (!node.IsMap() || !defaults.IsMap()) {
    return YAML::Dump(node) == YAML::Dump(defaults) ? YAML::Node(YAML::NodeType::Undefined) : node;
  }
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const YAML::Node changed = changed_entries(entry.second, defaults[key]);
    if (changed.IsDefined()) out[key] = changed;
  }
  return out.size() > 0 ? out : YAML::Node(YAML::NodeType::Undefined);
}

// The keys of a dotted path: "data.radius" -> {"data", "radius"}.
std::vector<std::string> dotted_keys(const std::string& path) {
  std::vector<std::string> keys;
  std::stringstream in(path);
  for (std::string key; std::getline(in, key, '.');) keys.push_back(key);
  return keys;
}

// Copies the entry at path[i..] of the mapping `from` into `to` (a Node shares what it refers
// to, so `to` is the caller's node), making the mappings above it where they are missing.
void copy_entry(const YAML::Node& from, YAML::Node to, const std::vector<std::string>& path, size_t i) {
  const std::string& key = path[i];
  if (i + 1 == path.size()) {
    to[key] = YAML::Clone(from[key]);
    return;
  }
  if (!to[key].IsMap()) to[key] = YAML::Node(YAML::NodeType::Map);
  copy_entry(from[key], to[key], path, i + 1);
}

}  // namespace

std::string changed_config_yaml(const ExperimentOptions& options, const std::vector<std::string>& whole_entries) {
  ExperimentOptions given = options, defaults;
  const YAML::Node written = YamlWriter::write(given);
  YAML::Node changed = changed_entries(written, YamlWriter::write(defaults));
  for (const std::string& entry : whole_entries) {
    if (!changed.IsDefined()) changed = YAML::Node(YAML::NodeType::Map);
    copy_entry(written, changed, dotted_keys(entry), 0);
  }
  if (!changed.IsDefined()) return "{}\n";
  YAML::Emitter out;
  out << changed;
  return std::string(out.c_str()) + "\n";
}

std::string resolved_config_yaml(const ExperimentOptions& options) {
  YAML::Emitter out;
  out << YamlWriter::write(options);
  return std::string(out.c_str()) + "\n";
}

}  // namespace seqmatchnet
