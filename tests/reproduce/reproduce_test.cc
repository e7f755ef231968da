// Suites: parsing and its errors, a tiny suite end to end on stand-ins (table, CSV, figures),
// resuming a finished batch, cells whose data is unavailable, and the suites shipped in
// configs/paper/ all parse.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "seqmatchnet/reproduce/runner.h"
#include "seqmatchnet/reproduce/suite.h"
#include "seqmatchnet/reproduce/table.h"
#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

class Reproduce : public test::TempFolderTest {
 protected:
  Reproduce() : TempFolderTest("reproduce_") {}

  // A stand-in small enough to train in a second: 600 frames, D = 32.
  void write_stand_in(const std::string& name, int seed) {
    fs::create_directories(dir() / "stand-ins");
    write_file("stand-ins/" + name + ".yaml", R"(description: "tiny simulated )" + name + R"("
experiment:
  data:
    source: synthetic
    synthetic: {seed: )" + std::to_string(seed) + R"(, world_seed: 5, reference_frames: 600, dim: 32}
    splits:
      train: {reference: [0, 400], query: [0, 400]}
      test:  {reference: [400, 600], query: [400, 590]}
    radius: {eval: 4, train_positive: 4, train_negative: 20}
  train: {epochs: 1, optimizer: adam, lr: 0.0005, weight_decay: 0.0}
)");
  }

  std::string write_suite() {
    write_stand_in("a-sim", 1);
    write_stand_in("b-sim", 2);
    return write_file("tiny.yaml", R"(title: "Tiny table"
base: {eval: {seq_len: 5}}
datasets:
  a: {label: A, release: nordland-sw, stand_ins: [a-sim]}
  b: {label: B, stand_ins: [b-sim]}
columns:
  - {name: A, test: a}
  - {name: B, test: b}
rows:
  - name: Raw
    train: none
    published: {A: 0.50/0.60/0.70}
  - name: Trained on the other
    train_for: {a: b, b: a}
    published: {A: 0.70/0.80/0.90, B: 0.10/0.20/0.30}
not_implemented:
  - {name: SeqNet, reason: outside this tool}
)");
  }
};

TEST(Suite, PublishedValuesAndAssignments) {
  const auto p = parse_published("0.76/0.89/0.97");
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ((*p)[0], 0.76);
  EXPECT_DOUBLE_EQ((*p)[2], 0.97);
  EXPECT_FALSE(parse_published("0.76/0.89"));
  EXPECT_FALSE(parse_published("0.76/0.89/0.97/1"));
  EXPECT_FALSE(parse_published("0.76/x/0.97"));
  EXPECT_FALSE(parse_published("1.5/0.2/0.3"));
  const std::vector<std::string> a = flatten_assignments(YAML::Load("{train: {epochs: 2, loss: single}, eval: {recall_at: [1, 5]}}"));
  EXPECT_EQ(a, (std::vector<std::string>{"train.epochs=2", "train.loss=single", "eval.recall_at=[1, 5]"}));
  EXPECT_EQ(slug("Single / SeqMatch"), "single-seqmatch");
  EXPECT_EQ(slug("Oxford L=10"), "oxford-l-10");
}

TEST_F(Reproduce, BadSuitesNameTheKey) {
  const std::string base = "title: t\ndatasets: {a: {stand_ins: [x]}}\ncolumns: [{name: A, test: a}]\n";
  EXPECT_TRUE(contains(error_of([&] { load_suite(write_file("s1.yaml", base + "rows: [{name: r, trian: none}]\n")); }),
                       "s1.yaml: rows[0].trian: unknown config key (known keys of rows[0]: name, train"));
  EXPECT_TRUE(contains(error_of([&] { load_suite(write_file("s2.yaml", base + "rows: [{name: r, train: c}]\n")); }),
                       "'c' is not one of the suite's datasets"));
  EXPECT_TRUE(contains(
      error_of([&] { load_suite(write_file("s3.yaml", base + "rows: [{name: r, published: {A: 0.1/0.2}}]\n")); }),
      "published.A: expected Recall@1/@5/@20"));
  EXPECT_TRUE(contains(
      error_of([&] { load_suite(write_file("s4.yaml", base + "rows: [{name: r, published: {Z: 0.1/0.2/0.3}}]\n")); }),
      "published.Z: not a column name"));
  EXPECT_EQ(error_of([&] { load_suite(write_file("s5.yaml", "title: t\ndatasets: {a: {stand_ins: [x]}}\ncolumns: A\n")); }),
            path("s5.yaml") + ": columns: expected a list of mappings, found 'A'");
  EXPECT_EQ(error_of([&] { load_suite(write_file("s6.yaml", base + "rows: [{name: r}]\nnot_implemented: [{name: x}]\n")); }),
            path("s6.yaml") + ": not_implemented[0].reason: expected a non-empty string");
  EXPECT_TRUE(contains(error_of([&] { load_suite(path("missing.yaml")); }), "missing.yaml"));
  EXPECT_EQ(error_of([&] { load_suite(write_file("s7.yaml", base + "rows: [{name: r, shortlist: S5}]\n")); }),
            path("s7.yaml") + ": rows[0].shortlist: 'S5' is not the name of a row");
  EXPECT_EQ(error_of([&] {
              load_suite(write_file("s8.yaml", base + "rows: [{name: S5, train: none}, {name: r, shortlist: S5}]\n"));
            }),
            path("s8.yaml") + ": rows[1].shortlist: row 'S5' trains nothing for column 'A' (the shortlist is its "
                              "trained SeqNet)");
}

// The comparison rows of Table 3 on tiny stand-ins: fixed descriptors, a SeqNet, and HVPR whose
// shortlist is the SeqNet row's model (trained once for both rows).
TEST_F(Reproduce, ComparisonRowsRunWithTheirShortlist) {
  torch::set_num_threads(2);
  write_stand_in("a-sim", 1);
  const Suite suite = load_suite(write_file("cmp.yaml", R"(title: "Comparison"
base: {eval: {seq_len: 5}}
datasets:
  a: {label: A, stand_ins: [a-sim]}
columns:
  - {name: A, test: a}
rows:
  - {name: Smoothing, train: none, set: {model.kind: smoothing}, published: {A: 0.1/0.2/0.3}}
  - {name: S5, set: {model.kind: seqnet, model.kernel_size: 3}, published: {A: 0.1/0.2/0.3}}
  - {name: HVPR, shortlist: S5, published: {A: 0.1/0.2/0.3}}
)"));
  ReproduceOptions o;
  o.synthetic = true;
  o.out = path("out");
  const ReproduceReport report = run_suite(suite, o);
  ASSERT_EQ(report.cells.size(), 3u);
  for (const CellResult& c : report.cells) EXPECT_TRUE(c.done) << c.row << ": " << c.reason;
  // Two trainings: the SeqNet (shared by S5 and HVPR's shortlist) and HVPR's transform.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir() / "out" / "train"), fs::directory_iterator()), 2);
  EXPECT_GT(report.cells[2].at(1), 0.0);
}

TEST_F(Reproduce, RunsEveryCellWritesTheTableAndResumes) {
  torch::set_num_threads(2);
  const Suite suite = load_suite(write_suite());
  ReproduceOptions o;
  o.synthetic = true;
  o.out = path("out");
  const ReproduceReport first = run_suite(suite, o);
  ASSERT_EQ(first.cells.size(), 4u);
  EXPECT_EQ(first.cells_run, 4);
  for (const CellResult& c : first.cells) {
    EXPECT_TRUE(c.done) << c.row << " / " << c.column << ": " << c.reason;
    EXPECT_EQ(c.recall.size(), 100u);
    EXPECT_TRUE(c.stand_in);
  }
  // Training on the other city: one run per training dataset, shared by nothing else here.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir() / "out" / "train"), fs::directory_iterator()), 2);
  for (const auto& run : fs::directory_iterator(dir() / "out" / "train")) {
    EXPECT_TRUE(fs::exists(run.path() / "distance_profile.png")) << run.path();  // Figure 2 of each trained model
    // Each trained model knows its data (simulated: no files) and its final test recall.
    std::ifstream metrics(run.path() / "metrics.json");
    EXPECT_EQ(nlohmann::json::parse(metrics)["provenance"]["data"]["source"], "synthetic") << run.path();
    EXPECT_TRUE(fs::exists(run.path() / "provenance.json")) << run.path();
    const LoadedCheckpoint best = load_checkpoint((run.path() / "checkpoints" / "best.pt").string());
    EXPECT_TRUE(best.integrity.verified);
    EXPECT_TRUE(contains(best.state.results_json, "\"test\"")) << best.state.results_json;
  }
  EXPECT_TRUE(fs::exists(dir() / "out" / "provenance.json"));  // the suite's: its file and the software
  EXPECT_TRUE(first.cells[2].train_data.find("tiny simulated b-sim") != std::string::npos);  // trained on b, tested on a
  // The trained transform beats the raw descriptors on the simulated route.
  EXPECT_GT(first.cells[2].at(1), first.cells[0].at(1));

  write_suite_outputs(suite, first, o.out);
  std::ifstream md(dir() / "out" / "table.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(contains(table, "# Tiny table — simulated stand-ins, not the paper's data"));
  EXPECT_TRUE(contains(table, "| Method | A (simulated stand-in) | B (simulated stand-in) |"));
  EXPECT_TRUE(contains(table, "| Raw | ours"));
  EXPECT_TRUE(contains(table, "paper 0.50/0.60/0.70"));
  EXPECT_TRUE(contains(table, fmt::format("ours {:.2f}/{:.2f}/{:.2f} (PR-AUC {:.2f})", first.cells[0].at(1),
                                          first.cells[0].at(5), first.cells[0].at(20), first.cells[0].pr_auc)));
  for (const CellResult& c : first.cells) {  // every evaluated cell records its precision-recall
    EXPECT_GT(c.pr_auc, 0) << c.row << " / " << c.column;
    EXPECT_LE(c.pr_auc, 1) << c.row << " / " << c.column;
    EXPECT_FALSE(c.pr_recall.empty()) << c.row << " / " << c.column;
    EXPECT_EQ(c.pr_recall.size(), c.pr_precision.size());
  }
  EXPECT_TRUE(contains(table, "SeqNet: outside this tool"));
  std::ifstream csv(dir() / "out" / "table.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 5);  // header + 4 cells
  EXPECT_TRUE(fs::exists(dir() / "out" / "figures" / "recall_at_n_a.png"));
  EXPECT_TRUE(fs::exists(dir() / "out" / "figures" / "recall_at_n_b.png"));
  EXPECT_TRUE(fs::exists(dir() / "out" / "figures" / "pr_curve_a.png"));
  EXPECT_TRUE(fs::exists(dir() / "out" / "figures" / "pr_curve_b.png"));

  // A second run finds every cell done and computes nothing, with the same numbers.
  const ReproduceReport second = run_suite(suite, o);
  EXPECT_EQ(second.cells_run, 0);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(second.cells[i].recall, first.cells[i].recall);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(second.cells[i].pr_auc, first.cells[i].pr_auc);
  // A lost cell file (interrupted before its evaluation) is recomputed alone, training reused.
  fs::remove(dir() / "out" / "cells" / "trained-on-the-other__b.json");
  const ReproduceReport third = run_suite(suite, o);
  EXPECT_EQ(third.cells_run, 1);
  EXPECT_EQ(third.cells[3].train_seconds, 0);
  EXPECT_EQ(third.cells[3].recall, first.cells[3].recall);
}

// The table says what each column's data is: "simulated stand-in" only for the simulator, a
// real-data stand-in by its own description, the authors' release by nothing at all.
TEST_F(Reproduce, ColumnsNameTheirDataSimulatedRealOrReleased) {
  const Suite suite = load_suite(write_suite());
  const auto cell = [](const std::string& column, bool stand_in, bool simulated, const std::string& data) {
    CellResult c;
    c.row = "Raw";
    c.column = column;
    c.done = true;
    c.stand_in = stand_in;
    c.simulated = simulated;
    c.test_data = data;
    c.recall.assign(100, 0.5);
    c.radius = 10;
    c.num_queries = 300;
    return c;
  };
  const std::string real = "Nordland 64x32 real frames (stand-in for the authors' NetVLAD Nordland)";
  ReproduceReport mixed;
  mixed.cells = {cell("A", true, true, "tiny simulated a-sim"), cell("B", true, false, real)};
  const std::string md = format_table_markdown(suite, mixed);
  EXPECT_TRUE(contains(md, "# Tiny table — stand-ins, not the paper's data (see Data)\n")) << md;
  EXPECT_TRUE(contains(md, "| Method | A (simulated stand-in) | B (" + real + ") |")) << md;
  EXPECT_FALSE(contains(md, "simulated stand-ins, not")) << md;
  const std::string html = format_table_html(suite, mixed, path("out"));
  EXPECT_TRUE(contains(html, "<th>B (Nordland 64x32 real frames (stand-in for the authors&#39; NetVLAD Nordland))</th>"));
  EXPECT_TRUE(contains(html, "<td>ours 0.50/0.50/0.50<br>paper 0.50/0.60/0.70<br>diff +0.00/-0.10/-0.20</td>")) << html;

  ReproduceReport released;
  released.cells = {cell("A", false, false, "authors' release: nordland-sw")};
  const std::string plain = format_table_markdown(suite, released);
  EXPECT_TRUE(contains(plain, "# Tiny table\n")) << plain;
  EXPECT_TRUE(contains(plain, "| Method | A | B |")) << plain;
  EXPECT_FALSE(contains(plain, "stand-in")) << plain;
}

TEST_F(Reproduce, WithoutSyntheticUnreleasedDataIsSkippedWithTheReason) {
  const Suite suite = load_suite(write_suite());
  ReproduceOptions o;
  o.out = path("out");
  const DatasetSource b = resolve_dataset_source(suite, "b", o);
  EXPECT_FALSE(b.available);
  EXPECT_TRUE(contains(b.reason, "B is not in the authors' data release"));
  // The release's struct files are there, its descriptors are not: say where to get them.
  o.release_root = path("release");
  fs::create_directories(dir() / "release" / "descData" / "netvlad-pytorch");
  const std::string message = error_of([&] { resolve_dataset_source(suite, "a", o); });
  EXPECT_TRUE(contains(message, "nordland-clean-summer.npy: file not found"));
  EXPECT_TRUE(contains(message, "github.com/oravus"));
  // With both descriptor files present, the release is the source.
  for (const char* season : {"summer", "winter"})
    write_file(std::string("release/descData/netvlad-pytorch/nordland-clean-") + season + ".npy", "");
  const DatasetSource a = resolve_dataset_source(suite, "a", o);
  EXPECT_TRUE(a.available);
  EXPECT_EQ(a.description, "authors' release: nordland-sw");
  EXPECT_FALSE(a.stand_in);
}

TEST(Suite, ShippedSuitesParseAndTheirStandInsExist) {
  for (const char* name : {"table1", "table2", "table3", "table4", "calibration"}) {
    const std::string file = std::string(SEQMATCHNET_SOURCE_DIR) + "/configs/paper/" + name + ".yaml";
    const Suite suite = load_suite(file);
    EXPECT_FALSE(suite.rows.empty()) << name;
    for (const auto& [key, d] : suite.datasets) {
      ReproduceOptions o;
      o.synthetic = true;
      // Resolving reads each stand-in file; the simulated ones are always available.
      EXPECT_NO_THROW(resolve_dataset_source(suite, key, o)) << name << " " << key;
      EXPECT_TRUE(fs::exists(fs::path(file).parent_path() / "stand-ins" / (d.stand_ins.back() + ".yaml"))) << key;
    }
    for (const SuiteRow& row : suite.rows) EXPECT_FALSE(row.published.empty()) << name << ": " << row.name;
  }
}

}  // namespace
}  // namespace seqmatchnet
