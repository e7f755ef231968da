#include "seqmatchnet/config/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace seqmatchnet {
namespace yaml_detail {

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    default: return "nothing";
  }
}

namespace {

[[noreturn]] void wrong_type(const YAML::Node& node, const std::string& key, const std::string& expected) {
  throw UserError(key + ": expected " + expected + ", found " + describe(node));
}

// YAML 1.2 core schema: decimal (leading zeros are still decimal: "010" is ten, "08" eight),
// 0x hexadecimal, 0o octal; an optional sign.
bool parse_int(const std::string& text, int64_t* out) {
  const size_t sign = !text.empty() && (text[0] == '+' || text[0] == '-') ? 1 : 0;
  std::string digits = text;
  int base = 10;
  if (text.compare(sign, 2, "0x") == 0 || text.compare(sign, 2, "0X") == 0) {
    base = 16;
  } else if (text.compare(sign, 2, "0o") == 0) {
    base = 8;
    digits = text.substr(0, sign) + text.substr(sign + 2);
  }
  if (digits.size() <= sign || !std::isalnum(static_cast<unsigned char>(digits[sign]))) return false;
  try {
    size_t used = 0;
    const long long v = std::stoll(digits, &used, base);
    if (used != digits.size()) return false;
    *out = v;
    return true;
  } catch (...) {
    return false;
  }
}

bool parse_double(const std::string& text, double* out) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) return false;
    *out = v;
    return true;
  } catch (...) {
    return false;
  }
}

template <typename T>
void convert_list(const YAML::Node& node, const std::string& key, std::vector<T>* out, const char* what) {
  if (!node.IsSequence()) wrong_type(node, key, std::string("a list of ") + what);
  std::vector<T> values;
  for (size_t i = 0; i < node.size(); ++i) {
    T v{};
    convert(node[i], key + "[" + std::to_string(i) + "]", &v);
    values.push_back(v);
  }
  *out = std::move(values);
}

}  // namespace

void convert(const YAML::Node& node, const std::string& key, bool* out) {
  if (!node.IsScalar()) wrong_type(node, key, "true or false");
  const std::string& s = node.Scalar();
  if (s == "true" || s == "True" || s == "yes") *out = true;
  else if (s == "false" || s == "False" || s == "no") *out = false;
  else wrong_type(node, key, "true or false");
}

void convert(const YAML::Node& node, const std::string& key, int64_t* out) {
  if (!node.IsScalar() || !parse_int(node.Scalar(), out)) wrong_type(node, key, "an integer");
}

void convert(const YAML::Node& node, const std::string& key, double* out) {
  if (!node.IsScalar() || !parse_double(node.Scalar(), out)) wrong_type(node, key, "a number");
}

void convert(const YAML::Node& node, const std::string& key, std::string* out) {
  if (node.IsNull()) {
    out->clear();
    return;
  }
  if (!node.IsScalar()) wrong_type(node, key, "a string");
  *out = node.Scalar();
}

void convert(const YAML::Node& node, const std::string& key, std::vector<int64_t>* out) {
  if (node.IsNull()) {
    out->clear();
    return;
  }
  convert_list(node, key, out, "integers");
}

void convert(const YAML::Node& node, const std::string& key, std::vector<double>* out) {
  if (node.IsNull()) {
    out->clear();
    return;
  }
  convert_list(node, key, out, "numbers");
}

void convert(const YAML::Node& node, const std::string& key, std::vector<std::string>* out) {
  if (node.IsNull()) {
    out->clear();
    return;
  }
  convert_list(node, key, out, "strings");
}

void convert(const YAML::Node& node, const std::string& key, std::map<std::string, std::string>* out) {
  std::map<std::string, std::string> values;
  for (const std::string& name : mapping_names(node, key)) convert(node[name], config_key(key, name), &values[name]);
  *out = std::move(values);
}

void convert(const YAML::Node& node, const std::string& key, YAML::Node* out) {
  mapping_names(node, key);  // a mapping (its contents are the owner's to read), or null
  *out = node.IsNull() ? YAML::Node(YAML::NodeType::Map) : YAML::Clone(node);
}

YAML::Node to_node(bool v) { return YAML::Node(v); }
YAML::Node to_node(int64_t v) { return YAML::Node(static_cast<long long>(v)); }
YAML::Node to_node(double v) { return YAML::Node(v); }
YAML::Node to_node(const std::string& v) { return v.empty() ? YAML::Node(YAML::NodeType::Null) : YAML::Node(v); }

template <typename T>
static YAML::Node list_node(const std::vector<T>& v) {
  if (v.empty()) return YAML::Node(YAML::NodeType::Null);
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& x : v) n.push_back(to_node(x));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}
YAML::Node to_node(const std::vector<int64_t>& v) { return list_node(v); }
YAML::Node to_node(const std::vector<double>& v) { return list_node(v); }
YAML::Node to_node(const std::vector<std::string>& v) { return list_node(v); }
YAML::Node to_node(const std::map<std::string, std::string>& v) {
  YAML::Node n(YAML::NodeType::Map);
  for (const auto& [name, value] : v) n[name] = to_node(value);
  return n;
}
YAML::Node to_node(const YAML::Node& v) { return YAML::Clone(v); }

void require_list(const YAML::Node& node, const std::string& key) {
  if (node && !node.IsNull() && !node.IsSequence()) wrong_type(node, key, "a list of mappings");
}

std::vector<std::string> mapping_names(const YAML::Node& node, const std::string& key) {
  std::vector<std::string> names;
  if (!node || node.IsNull()) return names;
  if (!node.IsMap()) wrong_type(node, key, "a mapping");
  for (const auto& entry : node) {
    const std::string name = entry.first.as<std::string>();
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      throw UserError(config_key(key, name) + ": given twice, expected each key once");
    }
    names.push_back(name);
  }
  return names;
}

void reject_unknown_keys(const YAML::Node& node, const std::string& prefix, const std::vector<std::string>& known) {
  std::vector<std::string> seen;
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) != known.end()) {
      // yaml-cpp keeps duplicate keys and lookups return the first: a second `train:` section
      // would be ignored without a word.
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        throw UserError(config_key(prefix, key) + ": given twice, expected each key once");
      }
      seen.push_back(key);
      continue;
    }
    std::ostringstream names;
    for (size_t i = 0; i < known.size(); ++i) names << (i ? ", " : "") << known[i];
    throw UserError(config_key(prefix, key) + ": unknown config key (known keys" +
                    (prefix.empty() ? "" : " of " + prefix) + ": " + names.str() + ")");
  }
}

}  // namespace yaml_detail

void apply_override(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UserError("--set " + assignment + ": expected key.path=value");
  }
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw UserError("--set " + assignment + ": value is not valid YAML (" + e.msg + ")");
  }
  // yaml-cpp nodes are handles: walk down, creating mappings as needed, keeping each handle.
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw UserError("--set " + assignment + ": empty key in '" + path + "'");
    parts.push_back(part);
  }
  if (!root || !root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = chain.back()[parts[i]];
    if (!child.IsMap()) {
      if (child.IsDefined() && !child.IsNull()) {
        throw UserError("--set " + assignment + ": '" + parts[i] + "' is not a section");
      }
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child = chain.back()[parts[i]];
    }
    chain.push_back(child);
  }
  chain.back()[parts.back()] = value;
}

YAML::Node load_yaml_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw UserError(path + ": config file not found");
  if (std::filesystem::is_directory(path)) throw UserError(path + ": is a folder, expected a YAML config file");
  try {
    YAML::Node node = YAML::LoadFile(path);
    if (node.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) throw UserError(path + ": expected a YAML mapping at the top level");
    return node;
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) throw UserError(path + ": cannot read the config file (" + e.msg + ")");
    throw UserError(path + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML (" + e.msg + ")");
  } catch (const std::ios_base::failure& e) {
    throw UserError(path + ": cannot read the config file (" + e.what() + ")");
  }
}

}  // namespace seqmatchnet
