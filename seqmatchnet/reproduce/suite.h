#pragma once
// An experiment suite: one table of the paper as a grid of cells, each a training run (or none)
// and an evaluation, with the published numbers beside it. Files live in configs/paper/.
//
//   title: "Table 1: ..."
//   release_root: seqnet-release   # where the authors' release is unpacked (default; --release-root)
//   base: {train: {epochs: 5}, eval: {seq_len: 5}}  # experiment keys every cell starts from
//   datasets:                                       # what a column's `test` and a row's `train` name
//     nordland: {label: Nordland, release: nordland-sw, stand_ins: [nordland-64x32, nordland-sim]}
//   columns: [{name: Nordland, test: nordland, set: {eval.seq_len: 10}}]
//   rows:
//     - name: Single / Single
//       train: same            # same (the column's dataset) | none (raw descriptors) | a dataset key
//       train_for: {oxford: brisbane}   # per test dataset, overrides `train` (cross-city tables)
//       set: {train.loss: single}
//       shortlist: SeqNet (S5)   # HVPR: that row's model (same column) shortlists, this row re-ranks
//       published: {Nordland: 0.59/0.75/0.86}     # per column name; absent = not in the paper
//   not_implemented: [{name: SeqNet (S5), reason: "..."}]
//
// A cell's experiment is built from key assignments applied in order: base, the dataset (its
// release preset, or with --synthetic its first available stand-in, configs/paper/stand-ins/),
// the row's set, the column's set, the command line's --set.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace seqmatchnet {

struct SuiteDataset {
  std::string key;
  std::string label;                   // as the paper names it
  std::string release;                 // preset of data.source seqnet-release; empty = not released
  std::vector<std::string> stand_ins;  // stand-in names, first available wins (--synthetic)
};

struct SuiteColumn {
  std::string name;
  std::string test;                     // dataset key
  std::vector<std::string> set;         // "key=value" assignments
};

using PublishedRecall = std::array<double, 3>;  // Recall@1, @5, @20

struct SuiteRow {
  std::string name;
  std::string train = "same";                     // same | none | dataset key
  std::map<std::string, std::string> train_for;   // test dataset key -> train dataset key
  std::vector<std::string> set;
  std::map<std::string, PublishedRecall> published;  // column name -> the paper's numbers
  // Hierarchical retrieval (eval.hierarchical): the name of the row whose trained sequence
  // descriptor (a SeqNet) shortlists for this row's model in the same column; "" = none.
  std::string shortlist;

  // The dataset this row trains on for a column testing `test`; empty = no training.
  std::string train_dataset(const std::string& test) const;
};

struct Suite {
  std::string file;
  std::string name;  // file stem: table1, ...
  std::string title;
  std::string release_root = "seqnet-release";  // relative to where reproduce runs
  std::vector<std::string> base;  // assignments
  std::map<std::string, SuiteDataset> datasets;
  std::vector<SuiteColumn> columns;
  std::vector<SuiteRow> rows;
  std::vector<std::pair<std::string, std::string>> not_implemented;  // row name, reason
};

// Reads and checks a suite file. UserError "<file>: <key>: expected ..." on unknown keys, missing
// fields, a column or row naming an unknown dataset, or a published value that is not "a/b/c".
Suite load_suite(const std::string& path);

// Flattens a YAML map into "a.b.c=value" assignments (sequences and scalars are leaves, emitted
// in flow style so apply_override parses them back).
std::vector<std::string> flatten_assignments(const YAML::Node& node, const std::string& prefix = "");

// "0.76/0.89/0.97" -> {0.76, 0.89, 0.97}; nullopt when it is not three numbers.
std::optional<PublishedRecall> parse_published(const std::string& text);

}  // namespace seqmatchnet
