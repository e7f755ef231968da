// Image models with the real binary, as a user runs them: `train` with model.kind cnn on pixels
// from a .npy, `eval` of its checkpoint, `export` reloaded in Python (the robot's side) giving
// the C++ descriptors, `describe --model` with the export, `--nproc 2` equal to one process, a
// TorchScript backbone fine-tuned with a frozen prefix, and every bad input as one line.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/model/checkpoint.h"
#include "tests/support/cli_run.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace cli_image_model_test {

namespace fs = std::filesystem;

class CliImageModel : public test::TempFolderTest {
 protected:
  CliImageModel() : TempFolderTest("cli_image_model_") {}

  test::RunResult run(const std::string& args) { return test::run_seqmatchnet_in(dir(), args); }

  // A route of n frames of h x w grey (or RGB) pixels: windows of a smooth random texture three
  // columns apart; the query one column later, darker and noisier. Writes ref.npy, qry.npy and
  // positions.npy (the frame index).
  void write_route(int64_t n, int64_t channels = 1) {
    torch::manual_seed(5);
    const int64_t h = 16, w = 32;
    torch::Tensor world = torch::rand({h, w + 3 * n + 2}) * 255;
    ImageStack ref, qry;
    for (ImageStack* s : {&ref, &qry}) {
      s->frames = n;
      s->height = h;
      s->width = w;
      s->channels = channels;
    }
    for (int64_t i = 0; i < n; ++i) {
      const torch::Tensor r = world.narrow(1, 3 * i, w);
      const torch::Tensor q = (world.narrow(1, 3 * i + 1, w) * 0.6 + torch::randn({h, w}) * 10).clamp(0, 255);
      for (auto [s, t] : {std::pair{&ref, r}, {&qry, q}}) {
        const torch::Tensor px = t.round().to(torch::kUInt8).contiguous();
        for (int64_t k = 0; k < h * w; ++k) {
          for (int64_t c = 0; c < channels; ++c) s->pixels.push_back(px.view(-1)[k].item<uint8_t>());
        }
      }
    }
    write_npy_image_stack(path("ref.npy"), ref);
    write_npy_image_stack(path("qry.npy"), qry);
    std::vector<double> positions;
    for (int64_t i = 0; i < n; ++i) positions.push_back(static_cast<double>(i));
    write_npy(path("positions.npy"), MatrixView<double>(n, 1, positions.data()));
  }

  // An experiment on that route; `model` is the model section's YAML body.
  std::string config(const std::string& model, const std::string& train_extra = "") {
    return write_file("cnn.yaml", "name: cnn\nseed: 9\n"
                                  "data:\n  source: files\n"
                                  "  reference: {pixels: ref.npy, positions: positions.npy}\n"
                                  "  query: {pixels: qry.npy, positions: positions.npy}\n"
                                  "  splits:\n    train: {reference: [0, 60], query: [0, 60]}\n"
                                  "    test: {reference: [60, 90], query: [60, 90]}\n"
                                  "  radius: {eval: 1, train_positive: 1, train_negative: 6}\n"
                                  "model: " + model + "\n"
                                  "train: {seq_len: 3, epochs: 2, batch_size: 8, cache_refresh: 30, negative_pool: 50, "
                                  "optimizer: adam, lr: 0.001, weight_decay: 0" + train_extra + "}\n"
                                  "eval: {seq_len: 3}\n");
  }

  nlohmann::json metrics(const std::string& run_dir) {
    return nlohmann::json::parse(test::read_file(path(run_dir + "/metrics.json")));
  }

  bool python_torch() {
    return std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0 && test::write_python_image_models(dir());
  }
};

TEST_F(CliImageModel, TrainEvalExportAndDescribeAgree) {
  write_route(90);
  const std::string cfg = config("{kind: cnn, cnn: {channels: [4, 8]}}");
  const test::RunResult trained = run("train " + cfg + " --out run");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_NE(trained.output.find("model: cnn, 2 stages"), std::string::npos) << trained.output;
  const nlohmann::json m = metrics("run");
  const double r1 = m["test"]["recall"]["1"].get<double>();
  const LoadedCheckpoint best = load_model(path("run/checkpoints/best.pt"), torch::kCPU);
  EXPECT_EQ(best.record.kind, ModelKind::kCnn);

  // eval of the checkpoint: the training run's own test recall.
  const test::RunResult evaluated = run("eval " + cfg + " --checkpoint run/checkpoints/best.pt --out ev");
  ASSERT_EQ(evaluated.exit_code, 0) << evaluated.output;
  EXPECT_DOUBLE_EQ(metrics("ev")["recall"]["1"].get<double>(), r1);

  // figures of the checkpoint: the trained curve beside the raw ones.
  const test::RunResult figures = run("figures " + cfg + " --checkpoint run/checkpoints/best.pt --out fig");
  ASSERT_EQ(figures.exit_code, 0) << figures.output;
  EXPECT_TRUE(fs::exists(path("fig/recall_at_n.png")));

  // The export: loaded back in C++ it gives the checkpoint's descriptors.
  const test::RunResult exported = run("export --checkpoint run/checkpoints/best.pt --out model.pt");
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  const torch::Tensor pixels = read_pixel_tensor(path("qry.npy"));
  const torch::Tensor expected = best.frame_encoder()->forward(pixels).detach();
  torch::jit::Module e = torch::jit::load(path("model.pt"));
  EXPECT_TRUE(torch::allclose(e.run_method("embed_pixels", pixels).toTensor(), expected, 1e-5, 1e-6));
  const test::RunResult info = run("info model.pt");
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("cnn"), std::string::npos) << info.output;

  // describe --model export.pt on the frames as PNG files: its forward() on describe's input.
  fs::create_directories(path("frames"));
  for (int64_t i = 0; i < 5; ++i) {
    const torch::Tensor frame = pixels[i].contiguous();
    cv::imwrite(path("frames/f" + std::to_string(i) + ".png"), cv::Mat(16, 32, CV_8UC1, frame.data_ptr<uint8_t>()));
  }
  const test::RunResult described =
      run("describe --images frames --method model --model model.pt --precision fp32 --out d.npy");
  ASSERT_EQ(described.exit_code, 0) << described.output;
  const torch::Tensor d = torch::from_blob(read_npy_float32(path("d.npy")).values.data(), {5, expected.size(1)}).clone();
  EXPECT_TRUE(torch::allclose(d, expected.slice(0, 0, 5), 1e-3, 1e-4)) << (d - expected.slice(0, 0, 5)).abs().max();

  // Python (Debian's python3-torch), as a robot loads it.
  if (!python_torch()) GTEST_SKIP() << "the Python half needs Debian's python3-torch and python3-numpy";
  ASSERT_EQ(std::system(("cd '" + dir().string() + "' && /usr/bin/python3 " SEQMATCHNET_SOURCE_DIR
                         "/tests/python/check_image_export.py model.pt qry.npy .")
                            .c_str()),
            0);
  const auto load = [&](const std::string& name, int64_t cols) {
    return torch::from_blob(read_npy_float32(path(name)).values.data(), {pixels.size(0), cols}).clone();
  };
  EXPECT_TRUE(torch::allclose(load("embed_pixels.npy", expected.size(1)), expected, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(load("forward.npy", expected.size(1)), expected, 1e-4, 1e-5));
  EXPECT_LT(load("match.npy", pixels.size(0)).diagonal().abs().max().item<double>(), 1e-3);
}

// data.*.images with an image model: the frames are decoded once into the cache as pixels
// (beside the patchnorm descriptors of the raw baselines), and a second run reads them from it.
TEST_F(CliImageModel, ImagesAreDecodedOnceIntoPixelsForACnn) {
  write_route(60);
  for (const std::string& which : {"ref", "qry"}) {
    const torch::Tensor pixels = read_pixel_tensor(path(which + ".npy"));
    fs::create_directories(path(which));
    for (int64_t i = 0; i < pixels.size(0); ++i) {
      const torch::Tensor frame = pixels[i].contiguous();
      cv::imwrite(path(which + "/" + std::to_string(i) + ".png"), cv::Mat(16, 32, CV_8UC1, frame.data_ptr<uint8_t>()));
    }
  }
  std::string text = test::read_file(config("{kind: cnn, cnn: {channels: [4, 8]}}"));
  text.replace(text.find("pixels: ref.npy"), 15, "images: ref");
  text.replace(text.find("pixels: qry.npy"), 15, "images: qry");
  text.replace(text.find("[60, 90]"), 8, "[40, 60]");
  text.replace(text.find("[60, 90]"), 8, "[40, 60]");
  text.replace(text.find("[0, 60]"), 7, "[0, 40]");
  text.replace(text.find("[0, 60]"), 7, "[0, 40]");
  text.replace(text.find("  splits:"), 0, "  describe: {size: [32, 16], patch: 8, cache: cache}\n");
  const std::string cfg = write_file("images.yaml", text);
  const test::RunResult first = run("train " + cfg + " --out a");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("frames decoded (32x16, 1 channel)"), std::string::npos) << first.output;
  const test::RunResult second = run("train " + cfg + " --out b");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("pixels from the cache"), std::string::npos) << second.output;
  EXPECT_EQ(metrics("a")["test"]["recall"]["1"], metrics("b")["test"]["recall"]["1"]);
  // The decoded frames are the PNGs' pixels.
  std::string cached;
  for (const auto& e : fs::directory_iterator(path("cache"))) {
    if (e.path().string().find("qry-") != std::string::npos && e.path().string().find("-pixels.npy") != std::string::npos)
      cached = e.path().string();
  }
  ASSERT_FALSE(cached.empty());
  EXPECT_TRUE(torch::equal(read_pixel_tensor(cached), read_pixel_tensor(path("qry.npy"))));
}

TEST_F(CliImageModel, TwoWorkersTrainTheOneProcessCnn) {
  write_route(90);
  // fp32: in bf16 the two workers' halves round apart (docs/distributed.md), beyond 1e-4.
  const std::string cfg = config("{kind: cnn, cnn: {channels: [4, 8]}}", ", frames_per_pass: 64, precision: fp32");
  const test::RunResult one = run("train " + cfg + " --out one");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const test::RunResult two = run("train " + cfg + " --out two --nproc 2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const LoadedCheckpoint a = load_checkpoint(path("one/checkpoints/last.pt"));
  const LoadedCheckpoint b = load_checkpoint(path("two/checkpoints/last.pt"));
  const std::vector<torch::Tensor> pa = a.model->parameters(), pb = b.model->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(torch::allclose(pa[i], pb[i], 1e-4, 1e-5)) << i << ": " << (pa[i] - pb[i]).abs().max().item<double>();
  }
  const nlohmann::json ha = metrics("one")["history"], hb = metrics("two")["history"];
  ASSERT_EQ(ha.size(), hb.size());
  for (size_t e = 0; e < ha.size(); ++e) EXPECT_NEAR(ha[e]["loss"].get<double>(), hb[e]["loss"].get<double>(), 1e-4);
}

// train.precision bf16 with a cnn: its convolutions and head through autocast, per-epoch losses
// within 2 % of fp32's on the same seed, test Recall@1 within 0.1 (30 test queries: 3 of them),
// and a float32 checkpoint that evaluates in fp32 like any other.
TEST_F(CliImageModel, ABf16CnnRunFollowsFp32sLossesAndItsCheckpointIsFloat32) {
  write_route(90);
  for (const char* p : {"fp32", "bf16"}) {
    const std::string cfg = config("{kind: cnn, cnn: {channels: [4, 8]}}", std::string(", precision: ") + p);
    const test::RunResult r = run("train " + cfg + " --set eval.precision=" + p + " --out " + p);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("the cnn through LibTorch's autocast") != std::string::npos,
              std::string(p) == "bf16")
        << r.output;
  }
  const nlohmann::json a = metrics("fp32"), b = metrics("bf16");
  EXPECT_EQ(b["precision"], "bf16");
  ASSERT_EQ(a["history"].size(), b["history"].size());
  for (size_t e = 0; e < a["history"].size(); ++e) {
    const double fa = a["history"][e]["loss"], fb = b["history"][e]["loss"];
    EXPECT_NEAR(fb, fa, 0.02 * fa) << "epoch " << e + 1;  // 0.5 % seen
  }
  EXPECT_NEAR(b["test"]["recall"]["1"].get<double>(), a["test"]["recall"]["1"].get<double>(), 0.1);
  const LoadedCheckpoint best = load_model(path("bf16/checkpoints/best.pt"), torch::kCPU);
  for (const torch::Tensor& t : best.model->parameters()) EXPECT_EQ(t.scalar_type(), torch::kFloat32);
  const test::RunResult ev = run("eval " + path("bf16/config.yaml") + " --checkpoint bf16/checkpoints/best.pt "
                                 "--set eval.precision=fp32 --out ev");
  ASSERT_EQ(ev.exit_code, 0) << ev.output;
  EXPECT_EQ(metrics("ev")["retrieval"]["precision"], "fp32");
}

TEST_F(CliImageModel, ATorchScriptBackboneIsFineTunedWithItsFrozenLayersKept) {
  if (!python_torch()) GTEST_SKIP() << "needs Debian's python3-torch to write the TorchScript backbone";
  write_route(90, 3);
  const std::string cfg = config("{kind: image_model, image_model: bn.pt, freeze: [conv1], head: linear, out_dim: 8}");
  const test::RunResult trained = run("train " + cfg + " --out ft");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_NE(trained.output.find("2 of 6 parameter tensors frozen"), std::string::npos) << trained.output;
  torch::jit::Module original = torch::jit::load(path("bn.pt"));
  const LoadedCheckpoint ft = load_checkpoint(path("ft/checkpoints/last.pt"));
  EXPECT_EQ(ft.record.kind, ModelKind::kImageModel);
  const auto param = [&](const std::string& name) { return ft.model->named_parameters()[name]; };
  EXPECT_TRUE(torch::equal(param("backbone_conv1_weight"), original.attr("conv1").toModule().attr("weight").toTensor()));
  const torch::Tensor layer2 = original.attr("layer2").toModule().attr("0").toModule().attr("weight").toTensor();
  EXPECT_FALSE(torch::allclose(param("backbone_layer2_0_weight"), layer2)) << "the trainable layer did not move";
  const test::RunResult exported = run("export --checkpoint ft/checkpoints/best.pt --out ft.pt");
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  ASSERT_EQ(std::system(("cd '" + dir().string() + "' && /usr/bin/python3 " SEQMATCHNET_SOURCE_DIR
                         "/tests/python/check_image_export.py ft.pt qry.npy .")
                            .c_str()),
            0);
}

TEST_F(CliImageModel, BadInputIsOneLineAndLeavesNoRun) {
  write_route(90);
  const auto expect_refused = [&](const std::string& cfg, std::initializer_list<std::string> needles) {
    test::expect_user_error(run("train " + cfg + " --out bad"), needles);
    EXPECT_FALSE(fs::exists(path("bad"))) << test::read_file(path(cfg));
  };
  const auto with = [&](const std::string& model, const std::string& from, const std::string& to) {
    std::string text = test::read_file(config(model));
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return write_file("bad.yaml", text);
  };
  write_npy(path("float.npy"), MatrixView<float>(2, 2, std::vector<float>(4, 1.0f).data()));
  expect_refused(with("{kind: cnn}", "reference: {pixels: ref.npy", "reference: {pixels: float.npy"),
                 {"float.npy: expected a uint8 image stack [N, H, W] or [N, H, W, 3], found dtype '<f4'"});
  std::vector<float> descriptors(90 * 8, 0.5f);
  write_npy(path("d.npy"), MatrixView<float>(90, 8, descriptors.data()));
  std::string text = test::read_file(config("{kind: cnn}"));
  for (const std::string& file : {"ref.npy", "qry.npy"}) text.replace(text.find("pixels: " + file), 8 + file.size(), "descriptors: d.npy");
  expect_refused(write_file("bad.yaml", text), {"model.kind cnn reads pixels", "data.reference/query.pixels"});
  std::vector<double> positions(80, 0.0);
  write_npy(path("p80.npy"), MatrixView<double>(80, 1, positions.data()));
  expect_refused(with("{kind: cnn}", "reference: {pixels: ref.npy, positions: positions.npy}",
                      "reference: {pixels: ref.npy, positions: p80.npy}"),
                 {"p80.npy: 80 positions, expected one per frame of ref.npy (90)"});
  expect_refused(config("{kind: image_model}"), {"model.image_model: expected a TorchScript backbone file"});
  expect_refused(config("{kind: cnn, freeze: [conv0]}"), {"model.freeze: expected no prefixes"});
  expect_refused(config("{kind: cnn, cnn: {kernel: 2}}"), {"model.cnn.kernel: expected an odd kernel side"});
  expect_refused(config("{kind: cnn}", ", augment: {brightness: 2}"), {"train.augment.brightness"});
  expect_refused(config("{kind: transform}", ", augment: {shift: 1}"), {"train.augment: expected all zero for model.kind transform"});
  expect_refused(config("{kind: cnn, cnn: {channels: [4, 4, 4, 4, 4, 4]}}"), {"too small for 5 poolings"});
  if (!python_torch()) GTEST_SKIP() << "the backbone cases need Debian's python3-torch";
  expect_refused(config("{kind: image_model, image_model: bad.pt}"), {"bad.pt: forward returned [1, 16, 2]", "expected [1, D]"});
  expect_refused(config("{kind: image_model, image_model: bn.pt, freeze: [conv9]}"),
                 {"model.freeze: 'conv9' starts no parameter name of bn.pt"});
}

}  // namespace cli_image_model_test
}  // namespace seqmatchnet
