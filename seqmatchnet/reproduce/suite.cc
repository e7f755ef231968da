#include "seqmatchnet/reproduce/suite.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/config/yaml_reader.h"

namespace seqmatchnet {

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

namespace {

// The suite file as written, read strictly (unknown keys, wrong types) through the same
// reflection as experiment files. What the reflection cannot check -- required values, names
// that must refer to the suite's datasets or columns, the published "a/b/c" texts -- is checked
// while resolving it into a Suite below. `set:` and `base:` stay free-form mappings here: their
// keys are experiment keys, checked when each cell's experiment is built from them.
struct DatasetEntry {
  std::string label;  // empty = the dataset's key
  std::string release;
  std::vector<std::string> stand_ins;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("label", label);
    v("release", release);
    v("stand_ins", stand_ins);
  }
};

struct ColumnEntry {
  std::string name, test;
  YAML::Node set;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("name", name);
    v("test", test);
    v("set", set);
  }
};

struct RowEntry {
  std::string name;
  std::string train = SuiteRow{}.train;
  std::map<std::string, std::string> train_for;
  YAML::Node set;
  std::map<std::string, std::string> published;
  std::string shortlist;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("name", name);
    v("train", train);
    v("train_for", train_for);
    v("set", set);
    v("published", published);
    v("shortlist", shortlist);
  }
};

struct NotImplementedEntry {
  std::string name, reason;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("name", name);
    v("reason", reason);
  }
};

struct SuiteFile {
  std::string title;
  std::string release_root = Suite{}.release_root;
  YAML::Node base;
  std::map<std::string, DatasetEntry> datasets;
  std::vector<ColumnEntry> columns;
  std::vector<RowEntry> rows;
  std::vector<NotImplementedEntry> not_implemented;

  template <class Visitor>
  void visit_fields(Visitor& v) {
    v("title", title);
    v("release_root", release_root);
    v("base", base);
    v.sections("datasets", datasets);
    v.sections("columns", columns);
    v.sections("rows", rows);
    v.sections("not_implemented", not_implemented);
  }
};

std::string list_item(const std::string& list, size_t i) { return list + "[" + std::to_string(i) + "]"; }

void require_name(const std::string& value, const std::string& prefix, const std::string& key) {
  require(!value.empty(), prefix, key, "a non-empty string");
}

void require_dataset(const Suite& s, const std::string& key, const std::string& where) {
  if (!s.datasets.count(key)) throw UserError(where + ": '" + key + "' is not one of the suite's datasets");
}

SuiteRow resolve_row(const Suite& s, const RowEntry& r, const std::string& where) {
  SuiteRow row;
  require_name(r.name, where, "name");
  row.name = r.name;
  row.train = r.train;
  if (row.train != "same" && row.train != "none") require_dataset(s, row.train, where + ".train");
  for (const auto& [test, train] : r.train_for) {
    require_dataset(s, test, where + ".train_for");
    require_dataset(s, train, where + ".train_for." + test);
  }
  row.train_for = r.train_for;
  row.set = flatten_assignments(r.set);
  row.shortlist = r.shortlist;
  for (const auto& [column, text] : r.published) {
    const std::string key = where + ".published." + column;
    const bool found = std::any_of(s.columns.begin(), s.columns.end(), [&](const SuiteColumn& c) { return c.name == column; });
    if (!found) throw UserError(key + ": not a column name of the suite");
    const auto value = parse_published(text);
    if (!value) throw UserError(key + ": expected Recall@1/@5/@20 as \"0.76/0.89/0.97\", got '" + text + "'");
    row.published[column] = *value;
  }
  return row;
}

// Checks the file's values and resolves them into the Suite the runner and tables use.
void resolve_suite(const SuiteFile& file, Suite& s) {
  require_name(file.title, "", "title");
  s.title = file.title;
  s.release_root = file.release_root;
  s.base = flatten_assignments(file.base);
  require(!file.datasets.empty(), "", "datasets", "a mapping of datasets");
  for (const auto& [key, d] : file.datasets) {
    require(!d.stand_ins.empty(), "datasets." + key, "stand_ins", "at least one stand-in");
    s.datasets[key] = SuiteDataset{key, d.label.empty() ? key : d.label, d.release, d.stand_ins};
  }
  require(!file.columns.empty(), "", "columns", "a non-empty list");
  for (size_t i = 0; i < file.columns.size(); ++i) {
    const ColumnEntry& c = file.columns[i];
    const std::string where = list_item("columns", i);
    require_name(c.name, where, "name");
    require_name(c.test, where, "test");
    require_dataset(s, c.test, where + ".test");
    s.columns.push_back(SuiteColumn{c.name, c.test, flatten_assignments(c.set)});
  }
  require(!file.rows.empty(), "", "rows", "a non-empty list");
  for (size_t i = 0; i < file.rows.size(); ++i) s.rows.push_back(resolve_row(s, file.rows[i], list_item("rows", i)));
  for (size_t i = 0; i < s.rows.size(); ++i) {
    if (s.rows[i].shortlist.empty()) continue;
    const auto it = std::find_if(s.rows.begin(), s.rows.end(), [&](const SuiteRow& r) { return r.name == s.rows[i].shortlist; });
    const std::string where = list_item("rows", i) + ".shortlist";
    if (it == s.rows.end()) throw UserError(where + ": '" + s.rows[i].shortlist + "' is not the name of a row");
    if (!it->shortlist.empty()) throw UserError(where + ": row '" + it->name + "' is hierarchical itself");
    for (const SuiteColumn& c : s.columns) {
      if (it->train_dataset(c.test).empty()) {
        throw UserError(where + ": row '" + it->name + "' trains nothing for column '" + c.name +
                        "' (the shortlist is its trained SeqNet)");
      }
    }
  }
  for (size_t i = 0; i < file.not_implemented.size(); ++i) {
    const NotImplementedEntry& n = file.not_implemented[i];
    require_name(n.name, list_item("not_implemented", i), "name");
    require_name(n.reason, list_item("not_implemented", i), "reason");
    s.not_implemented.emplace_back(n.name, n.reason);
  }
}

}  // namespace

Suite load_suite(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);  // its errors name the file already
  Suite s;
  s.file = path;
  s.name = std::filesystem::path(path).stem().string();
  try {
    SuiteFile file;
    YamlReader::read(root, "", file);
    resolve_suite(file, s);
  } catch (const UserError& e) {
    throw UserError(path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw UserError(path + ": " + e.msg);
  }
  return s;
}

}  // namespace seqmatchnet
