// report.html from the command line: train, eval and figures each write the run on one page, the
// `report` command makes it again, a suite folder gets its own, and the page renders in a real
// browser (headless Chromium) without errors and not blank. `--version` says what the build is.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_report_test {

namespace fs = std::filesystem;

using test::count_of;

class CliReport : public test::TempFolderTest {
 protected:
  CliReport() : TempFolderTest("cli_report_") {}

  test::RunResult run(const std::string& args) { return test::run_seqmatchnet_in(dir(), args); }

  nlohmann::json json_of(const std::string& name) { return nlohmann::json::parse(test::read_file(path(name))); }

  // A small simulated route, two epochs: seconds.
  void write_tiny_config() {
    write_file("tiny.yaml", R"(name: tiny
seed: 3
data:
  source: synthetic
  synthetic: {seed: 3, reference_frames: 600, dim: 16}
  splits:
    train: {reference: [0, 400], query: [0, 400]}
    val:   {reference: [400, 500], query: [400, 500]}
    test:  {reference: [500, 600], query: [500, 590]}
  radius: {eval: 4, train_positive: 4, train_negative: 20}
train: {epochs: 2}
eval: {seq_len: 5, recall_at: [1, 5, 20]}
)");
  }
};

TEST_F(CliReport, VersionNamesTheBuildLibTorchBlasAndDevices) {
  const test::RunResult r = run("--version");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("seqmatchnet " SEQMATCHNET_PROJECT_VERSION " (git ", 0), 0u) << r.output;
  for (const char* part : {" build, ", "\nLibTorch ", ", BLAS: ", ", devices: cpu", "\nROS node: "})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << " in:\n" << r.output;
}

TEST_F(CliReport, TrainEvalAndFiguresEachWriteTheirRunOnOnePage) {
  write_tiny_config();
  test::RunResult r = run("train tiny.yaml --out run");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("the run on one page: run/report.html"), std::string::npos) << r.output;
  const std::string page = test::read_file(path("run/report.html"));
  const nlohmann::json metrics = json_of("run/metrics.json");
  EXPECT_NE(page.find("<title>tiny: train</title>"), std::string::npos);
  // The results table holds the numbers of metrics.json: the trained model and both baselines.
  EXPECT_NE(page.find(fmt::format("<td class=\"num\">{:.3f}</td>", metrics["test"]["recall"]["1"].get<double>())),
            std::string::npos);
  EXPECT_NE(page.find(fmt::format("<td class=\"num\">{:.3f}</td>",
                                  metrics["raw_baseline"]["single_frame"]["recall"]["1"].get<double>())),
            std::string::npos);
  EXPECT_NE(page.find("raw, sequence matching (L=5)"), std::string::npos);
  // The precision-recall curves, the loss and the validation recall per epoch, embedded.
  EXPECT_EQ(count_of(page, "src=\"data:image/png;base64,"), 3u);
  EXPECT_NE(page.find(fmt::format("<td class=\"num\">{:.4f}</td>", metrics["history"][1]["loss"].get<double>())),
            std::string::npos);
  EXPECT_NE(page.find("config.yaml (every key, defaults included)"), std::string::npos);
  EXPECT_NE(page.find("name: tiny"), std::string::npos);
  const nlohmann::json provenance = json_of("run/provenance.json");
  EXPECT_NE(page.find(provenance["machine"]["cpu"].get<std::string>()), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);

  r = run("eval tiny.yaml --checkpoint run/checkpoints/best.pt --out ev");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string eval_page = test::read_file(path("ev/report.html"));
  EXPECT_NE(eval_page.find("<title>tiny: eval</title>"), std::string::npos);
  EXPECT_NE(eval_page.find(fmt::format("<td class=\"num\">{:.3f}</td>", json_of("ev/metrics.json")["recall"]["5"].get<double>())),
            std::string::npos);
  EXPECT_EQ(count_of(eval_page, "src=\"data:image/png;base64,"), 1u);  // its precision-recall curve

  r = run("figures tiny.yaml --checkpoint run/checkpoints/best.pt --out fig --start 0 --frames 80");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string figures_page = test::read_file(path("fig/report.html"));
  EXPECT_EQ(count_of(figures_page, "src=\"data:image/png;base64,"), 4u);  // the four figures of the folder
  EXPECT_NE(figures_page.find("distance_profile.png: The paper&#39;s Figure 2"), std::string::npos);
}

TEST_F(CliReport, ReportCommandMakesThePageAgainAndRefusesAFolderWithoutMetrics) {
  write_tiny_config();
  ASSERT_EQ(run("eval tiny.yaml --out ev").exit_code, 0);
  const std::string first = test::read_file(path("ev/report.html"));
  fs::remove(path("ev/report.html"));
  const test::RunResult r = run("report ev");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::read_file(path("ev/report.html")), first);
  fs::create_directories(path("empty"));
  test::expect_user_error(run("report empty"), {"empty/metrics.json: not found"});
  EXPECT_FALSE(fs::exists(path("empty/report.html")));
}

// The page as a reader sees it: Chromium loads it from the file alone (no network, no script),
// reports no failed resource, and the screenshot shows the page (not a blank or an error page).
TEST_F(CliReport, DemoPageRendersInHeadlessChromium) {
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "no " << chromium << " (Debian package chromium): the browser check is skipped";
  write_tiny_config();
  ASSERT_EQ(run("train tiny.yaml --out run").exit_code, 0);
  const std::string page = fs::absolute(path("run/report.html")).string();
  const std::string shot = path("shot.png"), log = path("chromium.log"), dom = path("dom.html");
  const std::string flags = "--headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
                            "--user-data-dir=" + path("profile") + " --enable-logging=stderr --v=0";
  const std::string render = fmt::format("timeout 120 {} {} --window-size=1200,1600 --screenshot={} file://{} > {} 2>&1",
                                         chromium, flags, shot, page, log);
  ASSERT_EQ(std::system(render.c_str()), 0) << test::read_file(log);
  const std::string dump = fmt::format("timeout 120 {} {} --dump-dom file://{} > {} 2>>{}", chromium, flags, page, dom, log);
  ASSERT_EQ(std::system(dump.c_str()), 0) << test::read_file(log);
  const std::string chromium_log = test::read_file(log);
  for (const char* failure : {"net::ERR_", "Failed to load resource", "Uncaught", "Not allowed to load"})
    EXPECT_EQ(chromium_log.find(failure), std::string::npos) << failure << " in:\n" << chromium_log;
  const std::string loaded = test::read_file(dom);
  EXPECT_NE(loaded.find("<h1>tiny: train</h1>"), std::string::npos);
  EXPECT_EQ(count_of(loaded, "<img "), 3u);

  const cv::Mat image = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << shot;
  EXPECT_EQ(image.cols, 1200);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image.reshape(1), mean, stddev);
  // Mostly white paper with text, tables and plots on it: not blank, not dark, not uniform.
  EXPECT_GT(mean[0], 180.0);
  EXPECT_GT(stddev[0], 20.0);
  int dark = 0;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) dark += image.at<cv::Vec3b>(y, x)[0] < 100;
  EXPECT_GT(dark, image.rows * image.cols / 200) << "almost no ink on the page";
}

}  // namespace cli_report_test
}  // namespace seqmatchnet
