#pragma once
// Filling Options structs from YAML, and writing them back, through their visit_fields().
//
// The reader is strict: a key the struct does not declare is an error naming it (a typo must
// never be silently ignored), and so is a value of the wrong type. Missing keys keep the
// struct's default, so the resolved config written back is complete.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/config/choice.h"
#include "seqmatchnet/config/fields.h"

namespace seqmatchnet {

namespace yaml_detail {
std::string describe(const YAML::Node& node);
void convert(const YAML::Node& node, const std::string& key, bool* out);
void convert(const YAML::Node& node, const std::string& key, int64_t* out);
void convert(const YAML::Node& node, const std::string& key, double* out);
void convert(const YAML::Node& node, const std::string& key, std::string* out);
void convert(const YAML::Node& node, const std::string& key, std::vector<int64_t>* out);
void convert(const YAML::Node& node, const std::string& key, std::vector<double>* out);
void convert(const YAML::Node& node, const std::string& key, std::vector<std::string>* out);
void convert(const YAML::Node& node, const std::string& key, std::map<std::string, std::string>* out);
void convert(const YAML::Node& node, const std::string& key, YAML::Node* out);
YAML::Node to_node(bool v);
YAML::Node to_node(int64_t v);
YAML::Node to_node(double v);
YAML::Node to_node(const std::string& v);
YAML::Node to_node(const std::vector<int64_t>& v);
YAML::Node to_node(const std::vector<double>& v);
YAML::Node to_node(const std::vector<std::string>& v);
YAML::Node to_node(const std::map<std::string, std::string>& v);
YAML::Node to_node(const YAML::Node& v);
// A typed choice (config/choice.h): the spelling as a string, anything else is an error listing
// the allowed spellings.
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
void convert(const YAML::Node& node, const std::string& key, E* out) {
  if (!node.IsScalar()) throw UserError(key + ": expected " + choice_list<E>() + ", found " + describe(node));
  *out = parse_choice_or_throw<E>(node.Scalar(), key);
}
template <typename E, std::enable_if_t<is_choice_v<E>, int> = 0>
YAML::Node to_node(E v) {
  return YAML::Node(choice_name(v));
}
// Throws UserError naming the first key of `node` not in `known`.
void reject_unknown_keys(const YAML::Node& node, const std::string& prefix, const std::vector<std::string>& known);
// Throws UserError unless `node` is absent, null or a list; names the key.
void require_list(const YAML::Node& node, const std::string& key);
// Throws UserError unless `node` is absent, null or a mapping; names the key. Returns its names
// in file order, rejecting one given twice.
std::vector<std::string> mapping_names(const YAML::Node& node, const std::string& key);
}  // namespace yaml_detail

// Reads the mapping `node` (at config path `prefix`) into `options`.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string prefix) : node_(node), prefix_(std::move(prefix)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      throw UserError(prefix_ + ": expected a mapping of keys, found " + yaml_detail::describe(node_));
    }
  }

  template <typename T>
  void operator()(const char* key, T& field) {
    known_.emplace_back(key);
    if (!node_ || node_.IsNull()) return;
    const YAML::Node value = node_[key];
    if (!value) return;
    yaml_detail::convert(value, config_key(prefix_, key), &field);
  }

  template <typename Options>
  void section(const char* key, Options& options) {
    known_.emplace_back(key);
    YAML::Node child;
    if (node_ && node_.IsMap() && node_[key]) child = node_[key];
    read(child, config_key(prefix_, key), options);
  }

  // A list of mappings, each read strictly as an Options at "<key>[i]". Absent keeps `list`.
  template <typename Options>
  void sections(const char* key, std::vector<Options>& list) {
    known_.emplace_back(key);
    if (!node_ || !node_.IsMap() || !node_[key]) return;
    const YAML::Node items = node_[key];
    const std::string path = config_key(prefix_, key);
    yaml_detail::require_list(items, path);
    list.clear();
    for (size_t i = 0; i < items.size(); ++i) {
      list.emplace_back();
      read(items[i], path + "[" + std::to_string(i) + "]", list.back());
    }
  }

  // A mapping of names to mappings, each read strictly as an Options at "<key>.<name>".
  template <typename Options>
  void sections(const char* key, std::map<std::string, Options>& named) {
    known_.emplace_back(key);
    if (!node_ || !node_.IsMap() || !node_[key]) return;
    const YAML::Node items = node_[key];
    const std::string path = config_key(prefix_, key);
    named.clear();
    for (const std::string& name : yaml_detail::mapping_names(items, path)) {
      read(items[name], config_key(path, name), named[name]);
    }
  }

  // Reads `options` from `node` and rejects unknown keys.
  template <typename Options>
  static void read(const YAML::Node& node, const std::string& prefix, Options& options) {
    YamlReader reader(node, prefix);
    options.visit_fields(reader);
    if (node && node.IsMap()) yaml_detail::reject_unknown_keys(node, prefix, reader.known_);
  }

 private:
  YAML::Node node_;
  std::string prefix_;
  std::vector<std::string> known_;
};

// Writes an Options struct (every field, defaults included) as a YAML mapping.
class YamlWriter {
 public:
  template <typename T>
  void operator()(const char* key, T& field) {
    node_[key] = yaml_detail::to_node(field);
  }

  template <typename Options>
  void section(const char* key, Options& options) {
    node_[key] = write(options);
  }

  template <typename Options>
  void sections(const char* key, std::vector<Options>& list) {
    YAML::Node items(YAML::NodeType::Sequence);
    for (const Options& item : list) items.push_back(write(item));
    node_[key] = items;
  }

  template <typename Options>
  void sections(const char* key, std::map<std::string, Options>& named) {
    YAML::Node items(YAML::NodeType::Map);
    for (const auto& [name, item] : named) items[name] = write(item);
    node_[key] = items;
  }

  template <typename Options>
  static YAML::Node write(const Options& options) {
    YamlWriter writer;
    const_cast<Options&>(options).visit_fields(writer);  // visit_fields only reads here
    return writer.node_;
  }

 private:
  YAML::Node node_{YAML::NodeType::Map};
};

// Applies one `--set key.path=value` override to the YAML tree `root` (value parsed as YAML, so
// `--set train.lr=0.01` gives a number and `--set eval.recall_at=[1,5]` a list). Throws
// UserError when the text has no '='.
void apply_override(YAML::Node& root, const std::string& assignment);

// Parses a YAML file; UserError naming the file on a missing file or a syntax error.
YAML::Node load_yaml_file(const std::string& path);

}  // namespace seqmatchnet
