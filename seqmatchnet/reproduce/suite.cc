#include "seqmatchnet/reproduce/suite.h"

#include <filesystem>
#include <set>
#include <sstream>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/config/yaml_reader.h"

namespace seqmatchnet {

namespace {

void require_keys(const YAML::Node& node, const std::string& where, const std::set<std::string>& allowed) {
  if (!node.IsMap()) throw UserError(where + ": expected a mapping");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw UserError(where + "." + key + ": unknown key (expected one of " + list + ")");
    }
  }
}

std::string required_string(const YAML::Node& node, const std::string& key, const std::string& where) {
  if (!node[key] || !node[key].IsScalar() || node[key].as<std::string>().empty())
    throw UserError(where + "." + key + ": expected a non-empty string");
  return node[key].as<std::string>();
}

std::vector<std::string> string_list(const YAML::Node& node, const std::string& where) {
  std::vector<std::string> out;
  if (!node) return out;
  if (!node.IsSequence()) throw UserError(where + ": expected a list");
  for (const auto& item : node) out.push_back(item.as<std::string>());
  return out;
}

}  // namespace

std::string SuiteRow::train_dataset(const std::string& test) const {
  const auto it = train_for.find(test);
  const std::string& t = it != train_for.end() ? it->second : train;
  if (t == "none") return "";
  return t == "same" ? test : t;
}

std::vector<std::string> flatten_assignments(const YAML::Node& node, const std::string& prefix) {
  std::vector<std::string> out;
  if (!node || node.IsNull()) return out;
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
      for (auto& a : flatten_assignments(kv.second, key)) out.push_back(std::move(a));
    }
    return out;
  }
  YAML::Emitter e;
  e << YAML::Flow << node;
  out.push_back(prefix + "=" + e.c_str());
  return out;
}

std::optional<PublishedRecall> parse_published(const std::string& text) {
  PublishedRecall r{};
  std::stringstream ss(text);
  std::string part;
  for (size_t i = 0; i < 3; ++i) {
    if (!std::getline(ss, part, '/')) return std::nullopt;
    try {
      size_t used = 0;
      r[i] = std::stod(part, &used);
      if (used != part.size() || r[i] < 0 || r[i] > 1) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (std::getline(ss, part)) return std::nullopt;
  return r;
}

Suite load_suite(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Suite s;
  s.file = path;
  s.name = std::filesystem::path(path).stem().string();
  const std::string& f = path;
  try {
    require_keys(root, f + ": suite", {"title", "release_root", "base", "datasets", "columns", "rows", "not_implemented"});
    s.title = required_string(root, "title", f + ": suite");
    if (root["release_root"]) s.release_root = root["release_root"].as<std::string>();
    s.base = flatten_assignments(root["base"]);
    if (!root["datasets"] || !root["datasets"].IsMap()) throw UserError(f + ": datasets: expected a mapping of datasets");
    for (const auto& kv : root["datasets"]) {
      SuiteDataset d;
      d.key = kv.first.as<std::string>();
      const std::string where = f + ": datasets." + d.key;
      require_keys(kv.second, where, {"label", "release", "stand_ins"});
      d.label = kv.second["label"] ? kv.second["label"].as<std::string>() : d.key;
      if (kv.second["release"] && !kv.second["release"].IsNull()) d.release = kv.second["release"].as<std::string>();
      d.stand_ins = string_list(kv.second["stand_ins"], where + ".stand_ins");
      if (d.stand_ins.empty()) throw UserError(where + ".stand_ins: expected at least one stand-in");
      s.datasets[d.key] = d;
    }
    const auto known = [&](const std::string& key, const std::string& where) {
      if (!s.datasets.count(key)) throw UserError(where + ": '" + key + "' is not one of the suite's datasets");
    };
    if (!root["columns"] || !root["columns"].IsSequence() || root["columns"].size() == 0)
      throw UserError(f + ": columns: expected a non-empty list");
    for (size_t i = 0; i < root["columns"].size(); ++i) {
      const YAML::Node c = root["columns"][i];
      const std::string where = f + ": columns[" + std::to_string(i) + "]";
      require_keys(c, where, {"name", "test", "set"});
      SuiteColumn col{required_string(c, "name", where), required_string(c, "test", where), flatten_assignments(c["set"])};
      known(col.test, where + ".test");
      s.columns.push_back(col);
    }
    if (!root["rows"] || !root["rows"].IsSequence() || root["rows"].size() == 0)
      throw UserError(f + ": rows: expected a non-empty list");
    for (size_t i = 0; i < root["rows"].size(); ++i) {
      const YAML::Node r = root["rows"][i];
      const std::string where = f + ": rows[" + std::to_string(i) + "]";
      require_keys(r, where, {"name", "train", "train_for", "set", "published"});
      SuiteRow row;
      row.name = required_string(r, "name", where);
      if (r["train"]) row.train = r["train"].as<std::string>();
      if (row.train != "same" && row.train != "none") known(row.train, where + ".train");
      if (r["train_for"]) {
        for (const auto& kv : r["train_for"]) {
          known(kv.first.as<std::string>(), where + ".train_for");
          known(kv.second.as<std::string>(), where + ".train_for." + kv.first.as<std::string>());
          row.train_for[kv.first.as<std::string>()] = kv.second.as<std::string>();
        }
      }
      row.set = flatten_assignments(r["set"]);
      if (r["published"]) {
        for (const auto& kv : r["published"]) {
          const std::string column = kv.first.as<std::string>();
          bool found = false;
          for (const auto& c : s.columns) found = found || c.name == column;
          if (!found) throw UserError(where + ".published." + column + ": not a column name of the suite");
          const auto value = parse_published(kv.second.as<std::string>());
          if (!value)
            throw UserError(where + ".published." + column + ": expected Recall@1/@5/@20 as \"0.76/0.89/0.97\", got '" +
                            kv.second.as<std::string>() + "'");
          row.published[column] = *value;
        }
      }
      s.rows.push_back(row);
    }
    if (root["not_implemented"]) {
      for (const auto& n : root["not_implemented"]) {
        require_keys(n, f + ": not_implemented", {"name", "reason"});
        s.not_implemented.emplace_back(required_string(n, "name", f + ": not_implemented"),
                                       required_string(n, "reason", f + ": not_implemented"));
      }
    }
  } catch (const YAML::Exception& e) {
    throw UserError(f + ": " + e.msg);
  }
  return s;
}

}  // namespace seqmatchnet
