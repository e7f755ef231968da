#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include <plplot/plstream.h>

#include "seqmatchnet/plot/line_plot.h"
#include "seqmatchnet/plot/matrix_image.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

// Recall@N-like curves, N = 1..100.
std::vector<plot::Series> recall_curves(int count) {
  std::vector<plot::Series> series;
  const char* names[] = {"SeqMatchNet", "SeqSLAM", "NetVLAD (single frame)", "Delta descriptors"};
  for (int k = 0; k < count; ++k) {
    plot::Series s{names[k % 4], {}, {}};
    for (int n = 1; n <= 100; ++n) {
      s.x.push_back(n);
      s.y.push_back(1 - (0.4 + 0.15 * k) * std::exp(-std::log(n) * (1.2 - 0.3 * k)));
    }
    series.push_back(s);
  }
  return series;
}

plot::LinePlotOptions recall_options() {
  plot::LinePlotOptions o;
  o.title = "Recall on Nordland summer vs winter";
  o.x_label = "N - number of top retrieved database images";
  o.y_label = "Recall@N";
  o.log_x = true;
  o.y_range = {{0.0, 1.02}};
  return o;
}

// A distance matrix with a band of low values along the diagonal, and the ground-truth and
// retrieved matches of each query (every 10th retrieved wrongly).
struct DistanceExample {
  Matrix<float> distances;
  std::vector<std::pair<double, double>> truth, retrieved;
};
DistanceExample distance_example(int64_t n, double band, uint32_t seed) {
  DistanceExample e{Matrix<float>(n, n), {}, {}};
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> noise(0.0f, 0.25f);
  for (int64_t r = 0; r < n; ++r) {
    for (int64_t c = 0; c < n; ++c) {
      e.distances(r, c) = static_cast<float>(1.6 - std::exp(-std::pow((r - c) / band, 2))) + noise(random);
    }
  }
  for (int64_t q = 0; q < n; q += 5) {
    e.truth.push_back({double(q), double(q)});
    e.retrieved.push_back({double(q), q % 50 == 25 ? double((q * 7 + 90) % n) : double(q + (q % 3) - 1 < 0 ? 0 : q + (q % 3) - 1)});
  }
  return e;
}

plot::MatrixImageOptions matrix_options(const std::string& title, const DistanceExample& e) {
  plot::MatrixImageOptions o;
  o.title = title;
  o.markers = {{"ground truth", e.truth, plot::MarkerStyle::kDot, 1.0, {}},
               {"retrieved", e.retrieved, plot::MarkerStyle::kCross, 1.0, {}}};
  return o;
}

class PlotTest : public test::TempFolderTest {
 protected:
  PlotTest() : TempFolderTest("seqmatchnet_plot_") {}
};

TEST_F(PlotTest, PngHasSignatureAndRequestedSize) {
  plot::LinePlotOptions o = recall_options();
  o.size = {640, 480};
  const std::string p = path("recall.png");
  plot::write_line_plot(p, recall_curves(3), o);
  const std::string png = test::read_file(p);
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(test::big_endian(png, 16), 640u);
  EXPECT_EQ(test::big_endian(png, 20), 480u);
  EXPECT_EQ(files_in_dir(), 1u);  // no temporary left behind
}

TEST_F(PlotTest, MatrixPngHasRequestedSize) {
  const DistanceExample e = distance_example(60, 3, 1);
  const std::string p = path("m.PNG");
  plot::write_matrix_image(p, e.distances, matrix_options("d", e), {500, 400});
  const std::string png = test::read_file(p);
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(test::big_endian(png, 16), 500u);
  EXPECT_EQ(test::big_endian(png, 20), 400u);
}

// cairo writes text as glyph outlines (<symbol> + <use>), not as <text>: check the document's
// size and that more series give more drawing.
TEST_F(PlotTest, SvgIsAnSvgDocumentOfTheRequestedSizeThatGrowsWithTheSeries) {
  plot::LinePlotOptions o = recall_options();
  o.size = {800, 500};
  plot::write_line_plot(path("one.svg"), recall_curves(1), o);
  plot::write_line_plot(path("three.svg"), recall_curves(3), o);
  const std::string one = test::read_file(path("one.svg")), three = test::read_file(path("three.svg"));
  EXPECT_TRUE(contains(one.substr(0, 200), "<?xml"));
  EXPECT_TRUE(contains(one, "<svg"));
  EXPECT_TRUE(contains(one, "</svg>"));
  EXPECT_TRUE(std::regex_search(one, std::regex(R"(<svg[^>]*width="800(pt|px)?")"))) << one.substr(0, 400);
  EXPECT_TRUE(std::regex_search(one, std::regex(R"(<svg[^>]*height="500(pt|px)?")"))) << one.substr(0, 400);
  const auto count = [](const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_GT(count(three, "<path"), count(one, "<path"));
  EXPECT_GT(count(three, "<use"), count(one, "<use"));  // the longer legend's glyphs
}

TEST_F(PlotTest, UnknownExtensionNamesThePath) {
  const std::string p = path("recall.pdf");
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, recall_curves(1)); }),
                       p + ": unknown plot format, expected .png or .svg"));
  const DistanceExample e = distance_example(10, 2, 1);
  EXPECT_TRUE(contains(error_of([&] { plot::write_matrix_image(path("noextension"), e.distances); }),
                       "noextension: unknown plot format"));
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(PlotTest, MissingFolderIsNamed) {
  const std::string folder = path("no_such_folder");
  const std::string message = error_of([&] { plot::write_line_plot(folder + "/r.png", recall_curves(2)); });
  EXPECT_TRUE(contains(message, folder));
  EXPECT_TRUE(contains(message, "does not exist"));
  EXPECT_FALSE(std::filesystem::exists(folder));
}

TEST_F(PlotTest, BadSeriesGiveUserErrorsAndLeaveNoFile) {
  const std::string p = path("bad.png");
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, {}); }), p + ": nothing to plot"));
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, {{"empty", {}, {}}}); }), "series 'empty' is empty"));
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, {{"a", {1, 2, 3}, {1, 2}}}); }),
                       "series 'a' has 3 x values but 2 y values"));
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, {{"n", {1, 2}, {1, NAN}}}); }), "not finite"));
  plot::LinePlotOptions log;
  log.log_x = true;
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, {{"z", {0, 1}, {1, 2}}}, log); }), "x <= 0"));
  plot::LinePlotOptions range;
  range.y_range = {{1, 1}};
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, recall_curves(1), range); }), "low < high"));
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(PlotTest, BadMatricesGiveUserErrorsAndLeaveNoFile) {
  const std::string p = path("bad.svg");
  EXPECT_TRUE(contains(error_of([&] { plot::write_matrix_image(p, Matrix<float>()); }), p + ": nothing to plot"));
  EXPECT_TRUE(contains(error_of([&] { plot::write_matrix_image(p, Matrix<float>(2, 2, INFINITY)); }), "no finite value"));
  plot::MatrixImageOptions o;
  o.markers = {{"retrieved", {{1, 1}, {1, 5}}, plot::MarkerStyle::kCross, 1.0, {}}};
  EXPECT_TRUE(contains(error_of([&] { plot::write_matrix_image(p, Matrix<float>(3, 4, 1.0f), o); }),
                       "marker 'retrieved' at (column 1.000000, row 5.000000) lies outside the 3x4 matrix"));
  EXPECT_TRUE(contains(error_of([&] { plot::write_matrix_panels(p, {}); }), "no panels"));
  EXPECT_TRUE(contains(error_of([&] { plot::write_matrix_panels(p, {{nullptr, {}}}); }), "a panel has no matrix"));
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(PlotTest, NonFiniteCellsAndConstantMatricesAreDrawn) {
  Matrix<float> m(20, 30, 2.0f);
  m(3, 4) = INFINITY;
  plot::write_matrix_image(path("flat.svg"), m);
  EXPECT_TRUE(contains(test::read_file(path("flat.svg")), "</svg>"));
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(PlotTest, ReplacesAnExistingFileAtomically) {
  const std::string p = write_file("r.svg", "old");
  plot::write_line_plot(p, recall_curves(2));
  EXPECT_TRUE(contains(test::read_file(p), "<svg"));
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(PlotTest, PrintsNothingOnANormalRun) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  plot::write_line_plot(path("r.png"), recall_curves(3), recall_options());
  const DistanceExample e = distance_example(50, 3, 2);
  plot::write_matrix_panels(path("p.svg"), {{&e.distances, matrix_options("a", e)}, {&e.distances, {}}});
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// An error inside PLplot (here: a colour that does not exist) is neither printed nor fatal: it becomes a
// UserError naming the file, and the half-drawn figure is removed.
TEST_F(PlotTest, PlplotErrorsBecomeUserErrors) {
  ::testing::internal::CaptureStderr();
  const std::string p = path("broken.png");
  const std::string message = error_of([&] {
    plot::write_figure(p, {}, 1, [](plstream& pls) {
      pls.col0(999);
    });
  });
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_TRUE(contains(message, p + ": plotting failed (PLplot: "));
  EXPECT_EQ(files_in_dir(), 0u);
  plot::write_line_plot(path("after.png"), recall_curves(1));  // PLplot still works
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(PlotTest, UnwritableFolderIsAUserError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can write anywhere";
  std::filesystem::create_directory(dir() / "ro");
  std::filesystem::permissions(dir() / "ro", std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  const std::string p = path("ro/r.png");
  EXPECT_TRUE(contains(error_of([&] { plot::write_line_plot(p, recall_curves(1)); }), p));
  std::filesystem::permissions(dir() / "ro", std::filesystem::perms::owner_all);
}

// Writes the sample figures to $SEQMATCHNET_PLOT_SAMPLES (a folder) for a person to look at.
TEST(PlotSamples, WriteWhenAsked) {
  const char* folder = std::getenv("SEQMATCHNET_PLOT_SAMPLES");
  if (folder == nullptr) GTEST_SKIP() << "set SEQMATCHNET_PLOT_SAMPLES to a folder to write sample figures";
  const std::string out = folder;
  plot::write_line_plot(out + "/recall.png", recall_curves(3), recall_options());
  plot::write_line_plot(out + "/recall.svg", recall_curves(3), recall_options());

  // Figure 2: mean distance between a query window and its true match at each position t.
  const int L = 10;
  plot::Series single{"single-frame mining", {}, {}}, sequence{"sequence mining", {}, {}};
  for (int t = -L / 2; t <= L / 2; ++t) {
    single.x.push_back(t);
    single.y.push_back(0.55 + 0.9 * (1 - std::exp(-std::abs(t) / 2.0)));
    sequence.x.push_back(t);
    sequence.y.push_back(0.6 + 0.12 * std::abs(t) / (L / 2.0));
  }
  plot::LinePlotOptions profile;
  profile.title = "Distance to the true match along the sequence";
  profile.x_label = "position t in the sequence";
  profile.y_label = "mean distance";
  plot::write_line_plot(out + "/profile.png", {single, sequence}, profile);
  sequence.markers_only = true;
  plot::write_line_plot(out + "/profile_markers.png", {single, sequence}, profile);
  plot::write_line_plot(out + "/profile_markers.svg", {single, sequence}, profile);

  const DistanceExample frames = distance_example(300, 2.5, 7), sequences = distance_example(300, 8, 7);
  plot::write_matrix_image(out + "/matrix.png", frames.distances, matrix_options("Single-frame distance", frames));
  plot::MatrixImageOptions grey = matrix_options("Sequence distance (grey)", sequences);
  grey.colour_map = plot::ColourMap::kGrey;
  plot::write_matrix_image(out + "/matrix_grey.png", sequences.distances, grey);
  plot::write_matrix_panels(out + "/panels.png", {{&frames.distances, matrix_options("Single-frame distance", frames)},
                                                  {&sequences.distances, matrix_options("Sequence distance", sequences)}});
  const DistanceExample big = distance_example(3000, 20, 3);
  plot::MatrixImageOptions many = matrix_options("3000 x 3000, block minimum", big);
  for (plot::MarkerSet& set : many.markers) set.size = 0.5;
  plot::write_matrix_image(out + "/matrix_3000.png", big.distances, many);
}

}  // namespace
}  // namespace seqmatchnet
