// `seqmatchnet describe` as a user runs it: a folder of the Nordland frames of data/ (written as
// PNG files) gives their patch-normalised descriptors; a TorchScript image model made by
// the test gives its own forward pass of the same pixels; a video gives its frames with their
// times; every bad input is one line, exit 2, and nothing written.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "seqmatchnet/data/io/matrix_io.h"
#include <nlohmann/json.hpp>

#include "tests/support/cli_run.h"
#include "tests/support/nordland_traversal.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_describe_test {

namespace fs = std::filesystem;

class CliDescribe : public test::TempFolderTest {
 protected:
  CliDescribe() : TempFolderTest("cli_describe_") {}

  test::RunResult run(const std::string& args) { return test::run_seqmatchnet_in(dir(), args); }

  // Frames i = 0..n-1 of a made-up route: grey gradients shifted by i, 48 x 24 pixels.
  std::vector<cv::Mat> write_frames(const std::string& folder, int n) {
    fs::create_directories(path(folder));
    std::vector<cv::Mat> frames;
    for (int i = 0; i < n; ++i) {
      cv::Mat im(24, 48, CV_8UC1);
      for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 48; ++x) im.at<uint8_t>(y, x) = static_cast<uint8_t>((x * 5 + y * 3 + i * 17) % 256);
      EXPECT_TRUE(cv::imwrite(path(folder + "/f" + std::to_string(i) + ".png"), im));
      frames.push_back(im);
    }
    return frames;
  }

  bool python_torch() { return test::write_python_image_models(dir()); }
};

TEST_F(CliDescribe, PatchNormOfAFolderWritesDescriptorsAndNamesInNaturalOrder) {
  write_frames("frames", 12);
  const test::RunResult r = run("describe --images frames --out d.npy --size 48x24 --patch 8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("12 images -> d.npy [12, 1152] float32"), std::string::npos) << r.output;
  const Matrix<float> d = read_descriptor_matrix(path("d.npy"));
  EXPECT_EQ(d.rows, 12);
  EXPECT_EQ(d.cols, 48 * 24);
  double norm = 0;
  for (int64_t c = 0; c < d.cols; ++c) norm += d(3, c) * d(3, c);
  EXPECT_NEAR(norm, 1.0, 1e-5);
  std::string expected;
  for (int i = 0; i < 12; ++i) expected += "f" + std::to_string(i) + ".png\n";  // f2 before f10
  EXPECT_EQ(test::read_file(path("d_names.txt")), expected);
  // HDF5 too, names beside the file.
  ASSERT_EQ(run("describe --images frames --out d.h5:/desc --size 48x24 --every-nth 4").exit_code, 0);
  EXPECT_EQ(read_descriptor_matrix(path("d.h5:/desc")).rows, 3);
  EXPECT_EQ(test::read_file(path("d_names.txt")), "f0.png\nf4.png\nf8.png\n");  // d.h5's names replace d.npy's
}

TEST_F(CliDescribe, ATorchScriptModelGivesItsForwardPassOfThePixels) {
  if (!python_torch()) GTEST_SKIP() << "Debian's python3-torch is not installed (it writes the test's TorchScript models)";
  const std::vector<cv::Mat> frames = write_frames("frames", 10);
  const std::string normalised = " --mean 0.5 0.5 0.5 --std 0.25 0.25 0.25";
  test::RunResult r = run("describe --images frames --model cnn.pt --batch 4 --out d.npy --precision fp32" + normalised);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[10, 16] float32 (model in fp32)"), std::string::npos) << r.output;
  const Matrix<float> d = read_descriptor_matrix(path("d.npy"));
  ASSERT_EQ(d.rows, 10);
  ASSERT_EQ(d.cols, 16);
  // The same forward pass, from the pixels as the test knows them: grey on three channels, / 255, normalised.
  torch::jit::Module model = torch::jit::load(path("cnn.pt"));
  model.eval();
  torch::Tensor x = torch::empty({10, 3, 24, 48});
  for (int i = 0; i < 10; ++i) {
    const torch::Tensor grey =
        torch::from_blob(frames[i].data, {24, 48}, torch::kUInt8).to(torch::kFloat32).div(255.0).sub(0.5).div(0.25);
    x[i] = grey.unsqueeze(0).expand({3, 24, 48});
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor expected = model.forward({x}).toTensor();
  double worst = 0;
  for (int i = 0; i < 10; ++i)
    for (int c = 0; c < 16; ++c) worst = std::max(worst, std::abs(d(i, c) - expected[i][c].item<double>()));
  EXPECT_LE(worst, 1e-5);
  // In bf16 (autocast: bf16 convolutions, float32 out) the same forward within bf16's rounding.
  r = run("describe --images frames --model cnn.pt --batch 4 --out b.npy --precision bf16" + normalised);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(model in bf16)"), std::string::npos) << r.output;
  const Matrix<float> b = read_descriptor_matrix(path("b.npy"));
  double bf16_worst = 0;
  for (int i = 0; i < 10; ++i)
    for (int c = 0; c < 16; ++c) bf16_worst = std::max(bf16_worst, static_cast<double>(std::abs(b(i, c) - d(i, c))));
  EXPECT_GT(bf16_worst, 0);     // it did run in bf16
  EXPECT_LT(bf16_worst, 0.02);  // 0.0016 seen for these descriptors of norm ~1
  // [B, D, 1, 1] is flattened to the same descriptors.
  r = run("describe --images frames --model cnn4d.pt --out d4.npy --precision fp32" + normalised);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_descriptor_matrix(path("d4.npy")).values, d.values);
  // A model that flattens with .view(B, -1) refuses channels-last images: it gets them as NCHW,
  // in both precisions.
  torch::jit::Module view = torch::jit::load(path("view.pt"));
  view.eval();
  const torch::Tensor view_expected = view.forward({x}).toTensor();
  for (const char* precision : {"fp32", "bf16"}) {
    r = run(std::string("describe --images frames --model view.pt --out v.npy --precision ") + precision + normalised);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Matrix<float> v = read_descriptor_matrix(path("v.npy"));
    ASSERT_EQ(v.cols, view_expected.size(1));
    const torch::Tensor got = torch::from_blob(const_cast<float*>(v.values.data()), {v.rows, v.cols}).clone();
    const double relative = ((got - view_expected).abs().max() / view_expected.abs().max()).item<double>();
    EXPECT_LT(relative, std::string(precision) == "fp32" ? 1e-6 : 0.01) << precision;
  }
  // Resized when --size is given: the model sees 24 x 12 images.
  r = run("describe --images frames --model cnn.pt --size 24x12 --out small.npy");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_descriptor_matrix(path("small.npy")).rows, 10);
}

TEST_F(CliDescribe, AVideoGivesItsFramesAndTheirTimes) {
  {
    cv::VideoWriter writer(path("drive.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, cv::Size(64, 32), false);
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 9; ++i) writer.write(cv::Mat(32, 64, CV_8UC1, cv::Scalar(i * 25)) + cv::Mat::eye(32, 64, CV_8UC1) * 200);
  }
  const test::RunResult r = run("describe --images drive.avi --every-nth 2 --out v.npy");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_descriptor_matrix(path("v.npy")).rows, 5);
  EXPECT_EQ(test::read_file(path("v_frames.csv")), "frame,seconds\n0,0.000000\n2,0.400000\n4,0.800000\n6,1.200000\n8,1.600000\n");
  EXPECT_EQ(test::read_file(path("v_names.txt")), "drive.avi#0\ndrive.avi#2\ndrive.avi#4\ndrive.avi#6\ndrive.avi#8\n");
}

TEST_F(CliDescribe, BadInputIsOneLineAndWritesNothing) {
  write_frames("frames", 6);
  const auto refused = [&](const std::string& args, std::initializer_list<std::string> needles) {
    test::expect_user_error(run(args), needles);
    EXPECT_FALSE(fs::exists(path("out.npy"))) << args;
    EXPECT_FALSE(fs::exists(path("out_names.txt"))) << args;
  };
  refused("describe --images nowhere --out out.npy", {"nowhere: not found (expected a folder of images"});
  fs::create_directories(path("empty"));
  refused("describe --images empty --out out.npy", {"empty: no image files in the folder"});
  const std::string whole = test::read_file(path("frames/f3.png"));
  write_file("frames/f3.png", whole.substr(0, whole.size() - 30));
  refused("describe --images frames --out out.npy --size 48x24", {"frames/f3.png: cannot decode: truncated"});
  write_file("frames/f3.png", whole);
  write_file("clip.mp4", "not a video at all");
  refused("describe --images clip.mp4 --out out.npy", {"clip.mp4: cannot open the video"});
  refused("describe --images frames --out out.npy --size 48x24 --patch 7",
          {"describe.patch: expected a patch side that divides the size 48x24, got 7"});
  refused("describe --images frames --out out.npy --size 48", {"--size: expected WIDTHxHEIGHT"});
  refused("describe --images frames --out out.csv", {"--out: out.csv: expected a .npy file or file.h5:/dataset"});
  refused("describe --images frames --out missing/out.npy", {"the folder missing does not exist"});
  refused("describe --images frames --method nothing --out out.npy", {"--method"});
  refused("describe --images frames --precision fp16 --out out.npy", {"--precision", "fp16"});
  cv::imwrite(path("frames/f4.png"), cv::Mat(20, 48, CV_8UC1, cv::Scalar(3)));
  refused("describe --images frames --model none.pt --out out.npy", {"none.pt: image model not found"});
  if (python_torch()) {
    refused("describe --images frames --model cnn.pt --out out.npy", {"f4.png: 48x20 pixels, expected 48x24 like f0.png"});
    refused("describe --images frames --model bad.pt --size 48x24 --out out.npy",
            {"bad.pt: forward returned [6, 16, 2] for [6, 3, 24, 48] images, expected [6, D]"});
    write_file("junk.pt", "not a model");
    refused("describe --images frames --model junk.pt --out out.npy", {"junk.pt: not a TorchScript module"});
  }
}

// Images as an experiment's data: train from data.*.images (described once, cached) gives the
// metrics of train from the descriptor files `describe` writes of the same images; eval of the
// run's config.yaml and match with --reference-images / --query-images use the cache.
TEST_F(CliDescribe, TrainFromImagesEqualsTrainFromTheDescriptorsDescribeWrote) {
  const int n = 400;
  for (const std::string season : {"summer", "winter"}) test::write_nordland_pngs(season, 0, n, path(season));
  Matrix<double> positions(n, 1);
  for (int i = 0; i < n; ++i) positions(i, 0) = i;
  write_matrix(path("positions.npy"), positions);
  ASSERT_EQ(run("describe --images summer --out summer.npy").exit_code, 0);
  ASSERT_EQ(run("describe --images winter --out winter.npy").exit_code, 0);
  const std::string common = R"(  splits:
    train: {reference: [20, 300], query: [20, 300]}
    test: {reference: [300, 400], query: [300, 400]}
  radius: {eval: 2, train_positive: 2, train_negative: 10}
model: {init: identity}
train: {epochs: 1, lr: 0.0001}
eval: {seq_len: 5, recall_at: [1, 5]}
)";
  write_file("files.yaml", "name: files\nseed: 5\ndata:\n  source: files\n"
                           "  reference: {descriptors: summer.npy, positions: positions.npy}\n"
                           "  query: {descriptors: winter.npy, positions: positions.npy}\n" + common);
  write_file("images.yaml", "name: images\nseed: 5\ndata:\n  source: files\n"
                            "  reference: {images: summer, positions: positions.npy}\n"
                            "  query: {images: winter, positions: positions.npy}\n"
                            "  describe: {cache: cache}\n" + common);
  test::RunResult r = run("train files.yaml --out a");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("train images.yaml --out b");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("summer: 400 frames described, cached as cache/summer-"), std::string::npos) << r.output;
  const nlohmann::json a = nlohmann::json::parse(test::read_file(path("a/metrics.json")));
  const nlohmann::json b = nlohmann::json::parse(test::read_file(path("b/metrics.json")));
  EXPECT_EQ(a["test"]["recall"], b["test"]["recall"]);
  EXPECT_EQ(a["raw_baseline"], b["raw_baseline"]);
  EXPECT_EQ(a["history"][0]["loss"], b["history"][0]["loss"]);
  const nlohmann::json provenance = nlohmann::json::parse(test::read_file(path("b/provenance.json")));
  EXPECT_EQ(provenance["data"]["files"]["reference"]["images"], "summer");
  EXPECT_EQ(provenance["data"]["describe"]["method"], "patchnorm");
  bool cached_input = false;
  for (const auto& f : provenance["inputs"])
    cached_input |= f["role"] == "data.reference.descriptors" && f["path"].get<std::string>().find("/cache/summer-") != std::string::npos;
  EXPECT_TRUE(cached_input) << provenance["inputs"].dump();

  r = run("eval b/config.yaml --checkpoint b/checkpoints/best.pt --out ev");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("summer: descriptors from the cache"), std::string::npos) << r.output;
  EXPECT_EQ(nlohmann::json::parse(test::read_file(path("ev/metrics.json")))["recall"], b["test"]["recall"]);

  // figures shows the places: the query frames beside their matches, framed by correctness.
  r = run("figures b/config.yaml --checkpoint b/checkpoints/best.pt --out fig --examples 6 --frames 60");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("matches.png"), std::string::npos) << r.output;
  const cv::Mat matches = cv::imread(path("fig/matches.png"));
  ASSERT_FALSE(matches.empty());
  EXPECT_GT(matches.rows, 6 * 120);  // six rows of thumbnails 120 pixels high
  const nlohmann::json fig = nlohmann::json::parse(test::read_file(path("fig/metrics.json")));
  ASSERT_EQ(fig["matches"].size(), 6u);
  int64_t previous = -1;
  for (const auto& m : fig["matches"]) {
    const int64_t q = m["query"];
    EXPECT_GT(q, previous);  // evenly spaced, in order
    previous = q;
    EXPECT_EQ(m["truth"], q);  // summer and winter frame i are the same place
    for (const char* kind : {"single_frame", "sequence"}) {
      const int64_t ref = m[kind]["reference"];
      EXPECT_EQ(m[kind]["correct"].get<bool>(), std::abs(ref - q) <= 2) << kind << " " << m.dump();
    }
  }
  EXPECT_NE(test::read_file(path("fig/report.html")).find("matches.png: Query frames beside"), std::string::npos);

  ASSERT_EQ(run("match --reference summer.npy --query winter.npy --top-k 3 --out m1.npy").exit_code, 0);
  r = run("match --reference-images summer --query-images winter --top-k 3 --out m2.npy");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::read_file(path("m1.npy")), test::read_file(path("m2.npy")));
  test::expect_user_error(run("match --reference summer.npy --reference-images summer --query winter.npy --out m3.npy"),
                          {"--reference: give descriptors or images of the traversal, not both"});
}

}  // namespace cli_describe_test
}  // namespace seqmatchnet
