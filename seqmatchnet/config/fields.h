#pragma once
// How a component's Options struct exposes its YAML keys.
//
// Every Options struct has, next to its documented fields:
//
//   template <class Visitor> void visit_fields(Visitor& v) {
//     v("num_frames", num_frames);      // one call per YAML key, in the order they are written
//     v("frame_spacing", frame_spacing);
//     v.section("reference", reference);  // a nested Options struct (its own visit_fields)
//     v.sections("rows", rows);           // std::vector<Row>: a list of mappings, "rows[i].<key>"
//     v.sections("datasets", datasets);   // std::map<std::string, Dataset>: "datasets.<name>.<key>"
//   }
//   void check(const std::string& prefix) const;  // throws UserError("<prefix>.<key>: expected ...")
//
// Field types a visitor understands: bool, int64_t, double, std::string (YAML null <-> ""),
// std::vector<int64_t>, std::vector<double>, std::vector<std::string>, std::map<std::string,
// std::string> (a mapping of names to strings), YAML::Node (a free-form mapping, kept as written
// for its owner to interpret, e.g. config key assignments), and typed choices (enums declaring
// choices(), see config/choice.h).
// The YAML reader (config/yaml_reader.h) uses visit_fields to fill the struct, rejecting unknown
// keys and wrong types; the writer uses it to dump the fully resolved config. Defaults therefore
// live in exactly one place: the struct's member initialisers.

#include <string>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

// "<prefix>.<key>", or "<key>" when prefix is empty.
inline std::string config_key(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// Throws UserError("<prefix>.<key>: expected <what>") unless `ok`.
inline void require(bool ok, const std::string& prefix, const std::string& key, const std::string& what) {
  if (!ok) throw UserError(config_key(prefix, key) + ": expected " + what);
}

}  // namespace seqmatchnet
