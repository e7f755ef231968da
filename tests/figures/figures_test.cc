// The figures of a run: the Figure-2 distance profiles (exact on a hand-made route, V vs flat on
// the simulator), the distance-matrix panels, the Recall@N curves, and the `figures` command
// (files written, PNG sizes, bad input).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/figures/distance_profile.h"
#include "seqmatchnet/figures/matrix_figure.h"
#include "seqmatchnet/figures/recall_curves.h"
#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace figures_test {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

constexpr double kPi = 3.14159265358979323846;

// Whether `path` is a PNG of width x height pixels.
::testing::AssertionResult is_png(const std::string& path, uint32_t width, uint32_t height) {
  const std::string png = test::read_file(path);
  if (png.size() < 24 || png.substr(0, 8) != std::string("\x89PNG\r\n\x1a\n", 8) || png.substr(12, 4) != "IHDR") {
    return ::testing::AssertionFailure() << path << " is not a PNG";
  }
  if (test::big_endian(png, 16) != width || test::big_endian(png, 20) != height) {
    return ::testing::AssertionFailure() << path << " is " << test::big_endian(png, 16) << "x" << test::big_endian(png, 20);
  }
  return ::testing::AssertionSuccess();
}

// A traversal of unit 2-D descriptors at the given angles (degrees), one continuous sequence,
// at the given 1-D positions.
Traversal angles_traversal(const std::string& name, const std::vector<double>& degrees,
                           const std::vector<double>& positions) {
  const int64_t n = static_cast<int64_t>(degrees.size());
  Traversal t;
  t.name = name;
  t.descriptors = torch::empty({n, 2}, torch::kFloat32);
  t.positions = torch::empty({n, 1}, torch::kFloat64);
  for (int64_t i = 0; i < n; ++i) {
    t.descriptors[i][0] = std::cos(degrees[i] * kPi / 180);
    t.descriptors[i][1] = std::sin(degrees[i] * kPi / 180);
    t.positions[i][0] = positions[i];
  }
  t.seq_bounds = single_sequence_bounds(n);
  return t;
}

// Distance of two unit vectors `degrees` apart.
double chord(double degrees) { return 2 * std::sin(degrees * kPi / 360); }

// Seven reference frames, L = 3: reference windows centred on frames 1..5 fit. The one query
// with a window (frame 1) is at angle 0 throughout. Centre distances: c2 0 < c5 d30 < c4 d40 <
// c1 = c3 d90; sequence distances: c5 (d40 + 2 d30)/3 < c3 (d90 + d40)/3 < c1 < c4 < c2.
SplitData hand_made_split() {
  SplitData s;
  s.name = SplitName::kTest;
  s.reference = angles_traversal("reference", {60, 90, 0, 90, 40, 30, 30}, {0, 1, 2, 3, 4, 5, 6});
  s.query = angles_traversal("query", {0, 0, 0}, {0, 1, 2});
  return s;
}

TEST(DistanceProfile, HandMadeRouteGivesTheProfilesByHand) {
  DistanceProfileOptions o;
  o.seq_len = 3;
  o.negatives = 2;
  o.negative_radius = 0.5;  // leaves out reference frame 1 only (position 1, as the query's centre)
  const DistanceProfile p = distance_profile(SeqMatchTransform{nullptr}, hand_made_split(), o, torch::kCPU);
  EXPECT_EQ(p.offsets, (std::vector<int64_t>{-1, 0, 1}));
  EXPECT_EQ(p.num_queries, 1);
  EXPECT_EQ(p.num_pairs, 2);
  // Single-frame mining picks c2 and c5; sequence mining c5 and c3.
  const std::vector<double> single = {(chord(90) + chord(40)) / 2, (chord(0) + chord(30)) / 2, (chord(90) + chord(30)) / 2};
  const std::vector<double> sequence = {(chord(40) + chord(0)) / 2, (chord(30) + chord(90)) / 2, (chord(30) + chord(40)) / 2};
  ASSERT_EQ(p.single.size(), 3u);
  ASSERT_EQ(p.sequence.size(), 3u);
  for (size_t t = 0; t < 3; ++t) {
    EXPECT_NEAR(p.single[t], single[t], 1e-5) << "t = " << p.offsets[t];
    EXPECT_NEAR(p.sequence[t], sequence[t], 1e-5) << "t = " << p.offsets[t];
  }
  EXPECT_NEAR(DistanceProfile::centre(p.single, p.offsets), single[1], 1e-5);
  EXPECT_NEAR(DistanceProfile::spread(p.sequence), chord(90) / 2 + chord(30) / 2 - chord(40) / 2, 1e-5);
}

TEST(DistanceProfile, NegativeRadiusLeavesFewerCandidatesThanAsked) {
  DistanceProfileOptions o;
  o.seq_len = 3;
  o.negatives = 50;
  o.negative_radius = 3.5;  // from position 1: only reference frames 5 and 6, and only 5's window fits
  const DistanceProfile p = distance_profile(SeqMatchTransform{nullptr}, hand_made_split(), o, torch::kCPU);
  EXPECT_EQ(p.num_pairs, 1);
  const std::vector<double> c5 = {chord(40), chord(30), chord(30)};
  for (size_t t = 0; t < 3; ++t) {
    EXPECT_NEAR(p.single[t], c5[t], 1e-5);
    EXPECT_NEAR(p.sequence[t], c5[t], 1e-5);
  }
}

TEST(DistanceProfile, SingleFrameIsEachAlone) {
  DistanceProfileOptions o;
  o.seq_len = 1;
  o.negatives = 1;
  o.negative_radius = 0.5;
  const DistanceProfile p = distance_profile(SeqMatchTransform{nullptr}, hand_made_split(), o, torch::kCPU);
  EXPECT_EQ(p.offsets, std::vector<int64_t>{0});
  EXPECT_EQ(p.num_queries, 3);  // at L = 1 every query frame has a window
  // Queries 0 and 1 take reference frame 2 (angle 0); query 2, at its place, the 30-degree frame 5.
  EXPECT_NEAR(p.single[0], (0 + 0 + chord(30)) / 3, 1e-5);
  EXPECT_NEAR(p.sequence[0], p.single[0], 1e-6);
}

TEST(DistanceProfile, NoQueryOrNoNegativeIsAUserError) {
  DistanceProfileOptions o;
  o.seq_len = 5;  // longer than the three query frames
  EXPECT_TRUE(contains(error_of([&] { distance_profile(SeqMatchTransform{nullptr}, hand_made_split(), o, torch::kCPU); }),
                       "test split: no query frame has a centred window of 5 frames"));
  o.seq_len = 3;
  o.negative_radius = 100;
  EXPECT_TRUE(contains(error_of([&] { distance_profile(SeqMatchTransform{nullptr}, hand_made_split(), o, torch::kCPU); }),
                       "negative radius 100"));
}

class FiguresTest : public test::TempFolderTest {
 protected:
  FiguresTest() : TempFolderTest("seqmatchnet_figures_") {}

  // A small simulated route (2 m between frames, a condition change between traversals).
  static SplitData simulated_split() {
    DataOptions options;
    options.synthetic.seed = 7;
    options.synthetic.reference_frames = 800;
    options.synthetic.dim = 32;
    const Dataset data = load_dataset(options);
    return *select_split(data, SplitName::kTest, /*whole_if_unset=*/true, 5);
  }
};

TEST_F(FiguresTest, SequenceMiningProfileIsFlatterThanSingleFrameMining) {
  const SplitData split = simulated_split();
  DistanceProfileOptions o;
  o.seq_len = 5;
  o.negative_radius = 20;
  o.max_queries = 400;
  const DistanceProfile p = distance_profile(SeqMatchTransform{nullptr}, split, o, torch::kCPU);
  EXPECT_EQ(p.num_queries, 400);
  EXPECT_EQ(p.num_pairs, 400 * 50);
  const double single_centre = DistanceProfile::centre(p.single, p.offsets);
  const double sequence_centre = DistanceProfile::centre(p.sequence, p.offsets);
  std::printf("single %.3f %.3f %.3f %.3f %.3f, sequence %.3f %.3f %.3f %.3f %.3f\n", p.single[0], p.single[1],
              p.single[2], p.single[3], p.single[4], p.sequence[0], p.sequence[1], p.sequence[2], p.sequence[3],
              p.sequence[4]);
  EXPECT_LT(DistanceProfile::spread(p.sequence), DistanceProfile::spread(p.single));
  EXPECT_GT(sequence_centre, single_centre);
  // The V: single-frame mining is lowest at the centre.
  EXPECT_EQ(std::min_element(p.single.begin(), p.single.end()) - p.single.begin(), 2);
  // What each mining minimises: the centre distance, resp. the mean over the window (Eq. 3).
  const auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
  EXPECT_LE(mean(p.sequence), mean(p.single) + 1e-6);

  write_distance_profile(path("profile.png"), p, "simulated", {640, 480});
  EXPECT_TRUE(is_png(path("profile.png"), 640, 480));
}

TEST_F(FiguresTest, MatrixFigureShowsTheStretchAndItsMatches) {
  const SplitData split = simulated_split();
  MatrixFigureOptions o;
  o.seq_len = 5;
  o.start = 100;
  o.frames = 150;
  o.margin = 10;
  o.eval_radius = 4;
  const MatrixFigure f = matrix_figure(SeqMatchTransform{nullptr}, split, o, torch::kCPU);
  EXPECT_EQ(f.query_begin, 100);
  EXPECT_EQ(f.query_end, 250);
  EXPECT_EQ(f.single.distances.cols, 150);
  EXPECT_EQ(f.single.distances.rows, f.reference_end - f.reference_begin);
  EXPECT_EQ(f.sequence.distances.rows, f.single.distances.rows);
  EXPECT_GT(f.reference_end - f.reference_begin, 2 * o.margin);  // the stretch's places and the margin
  EXPECT_FALSE(f.truth.empty());
  EXPECT_GT(f.single.evaluated, 100);  // queries with a true match somewhere
  EXPECT_GT(f.sequence.correct, f.single.correct);  // sequence matching helps on the simulator
  for (const auto& [c, r] : f.truth) {  // every dot is a reference frame within the radius
    const double d = (split.reference.positions[static_cast<int64_t>(r) + f.reference_begin] -
                      split.query.positions[static_cast<int64_t>(c) + f.query_begin])
                         .norm()
                         .item<double>();
    EXPECT_LE(d, 4.0);
  }
  write_matrix_figure(path("matrix.png"), f, "simulated", {1200, 500});
  EXPECT_TRUE(is_png(path("matrix.png"), 1200, 500));

  o.start = split.query.size();
  EXPECT_TRUE(contains(error_of([&] { matrix_figure(SeqMatchTransform{nullptr}, split, o, torch::kCPU); }),
                       "is outside the test split's query frames"));
}

TEST_F(FiguresTest, RecallCurvesOfReports) {
  const SplitData split = simulated_split();
  EvalOptions eval;
  eval.recall_at = recall_n_values(100);
  eval.seq_len = 1;
  const RecallCurve single = recall_curve("L = 1", evaluate(SeqMatchTransform{nullptr}, split, eval, 4, torch::kCPU));
  eval.seq_len = 5;
  const RecallCurve sequence = recall_curve("L = 5", evaluate(SeqMatchTransform{nullptr}, split, eval, 4, torch::kCPU));
  ASSERT_EQ(single.n.size(), 100u);
  EXPECT_EQ(single.n.front(), 1);
  EXPECT_EQ(single.n.back(), 100);
  EXPECT_GE(sequence.recall[0], single.recall[0]);
  write_recall_curves(path("recall.svg"), {single, sequence, {"by hand", {1, 10, 100}, {0.2, 0.5, 0.9}}}, "simulated");
  EXPECT_NE(test::read_file(path("recall.svg")).find("<svg"), std::string::npos);
  EXPECT_TRUE(contains(error_of([&] { write_recall_curves(path("bad.png"), {{"x", {1, 2}, {0.5}}}, ""); }),
                       "bad.png: recall curve 'x'"));
  EXPECT_TRUE(contains(error_of([&] { write_recall_curves(path("bad.png"), {}, ""); }), "no recall curves"));
  EXPECT_EQ(files_in_dir(), 1u);
}

// The command, as a user runs it.
class FiguresCommand : public test::TempFolderTest {
 protected:
  FiguresCommand() : TempFolderTest("seqmatchnet_figures_cli_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    write_file("route.yaml",
               "name: route\n"
               "data:\n  synthetic: {seed: 3, reference_frames: 500, dim: 16}\n"
               "  splits:\n    test: {reference: [200, 500], query: [200, 490]}\n"
               "  radius: {eval: 4, train_positive: 4, train_negative: 20}\n"
               "eval: {seq_len: 5}\n");
    CheckpointState state;
    state.seq_len = 5;
    torch::manual_seed(1);
    ModelOptions random;
    random.init = TransformInit::kRandom;
    save_checkpoint(path("model.pt"), make_transform(random, 16), nullptr, state);
  }

  // Runs the binary with `args` in the test's folder; returns the exit code, output in `log`.
  int run(const std::string& args, std::string* log) {
    const test::RunResult r = test::run_seqmatchnet_in(dir(), args);
    if (log) *log = r.output;
    return r.exit_code;
  }
};

TEST_F(FiguresCommand, WritesTheFourFigures) {
  std::string log;
  ASSERT_EQ(run("figures route.yaml --checkpoint model.pt --out figs --start 50 --frames 100", &log), 0) << log;
  for (const char* name : {"distance_profile.png", "recall_at_n.png", "pr_curve.png"}) {
    EXPECT_TRUE(is_png(path("figs/") + name, 900, 600)) << name;
  }
  EXPECT_TRUE(is_png(path("figs/distance_matrix.png"), 1500, 640));
  std::ifstream in(path("figs/metrics.json"));
  const nlohmann::json metrics = nlohmann::json::parse(in);
  EXPECT_EQ(metrics["distance_profile"]["t"].size(), 5u);
  EXPECT_EQ(metrics["distance_matrix"]["query"], nlohmann::json({50, 150}));
  EXPECT_EQ(metrics["recall_at_n"].size(), 3u);
  ASSERT_EQ(metrics["precision_recall"].size(), 3u);
  for (const auto& [name, pr] : metrics["precision_recall"].items()) {
    EXPECT_GE(pr["auc"].get<double>(), 0.0) << name;
    EXPECT_LE(pr["auc"].get<double>(), 1.0) << name;
    EXPECT_FALSE(pr["curve"]["recall"].empty()) << name;
  }
  EXPECT_TRUE(contains(log, "single-frame mining"));
  // Where the figures came from: the config and checkpoint with their digests; the model's own
  // training is unknown (this checkpoint was saved without provenance).
  EXPECT_TRUE(fs::exists(path("figs/provenance.json")));
  EXPECT_EQ(metrics["provenance"]["inputs"][1]["role"], "checkpoint");
  EXPECT_EQ(metrics["provenance"]["inputs"][1]["sha256"].get<std::string>().size(), 64u);
  EXPECT_TRUE(contains(metrics["model"]["trained_on"], "unknown"));

  ASSERT_EQ(run("figures route.yaml --out svg --format svg", &log), 0) << log;  // raw descriptors only
  for (const char* name : {"distance_profile.svg", "distance_matrix.svg", "recall_at_n.svg", "pr_curve.svg"}) {
    EXPECT_NE(test::read_file(path("svg/") + name).find("<svg"), std::string::npos) << name;
  }
  std::ifstream raw_in(path("svg/metrics.json"));
  EXPECT_EQ(nlohmann::json::parse(raw_in)["recall_at_n"].size(), 2u);
}

TEST_F(FiguresCommand, BadInputIsOneLineAndWritesNothing) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"figures route.yaml --checkpoint missing.pt --out figs", "missing.pt"},
      {"figures route.yaml --split nowhere --out figs", "--split"},
      {"figures route.yaml --start 290 --out figs", "--start: query frame 290 is outside the test split's query frames 0..289"},
      {"figures route.yaml --start=-1 --out figs", "--start: query frame -1"},
      {"figures route.yaml --format jpg --out figs", "--format"},
      {"figures route.yaml --set eval.seq_len=0 --out figs", "eval.seq_len"},
  };
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(run(c.args, &log), 2) << c.args << "\n" << log;
    // One error line, the last, naming the problem (info lines from loading may come before it).
    const std::string prefix = "seqmatchnet: error: ";
    const size_t at = log.rfind(prefix);
    ASSERT_NE(at, std::string::npos) << c.args << "\n" << log;
    EXPECT_EQ(log.find(prefix), at) << c.args << "\n" << log;
    EXPECT_EQ(log.find('\n', at), log.size() - 1) << c.args << "\n" << log;
    EXPECT_TRUE(contains(log.substr(at), c.message)) << c.args;
    EXPECT_EQ(log.find("internal error"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(path("figs"))) << c.args;
  }
}

}  // namespace figures_test
}  // namespace seqmatchnet
