// Image models as the trainer sees them: the built-in CNN and a TorchScript backbone read pixels,
// the sequence loss's gradient reaches their first layer, micro-batches give the one-pass
// gradient (and leave batch norm's statistics as one pass would), augmentation is a fixed
// function of its key, checkpoints rebuild the same model, and the export computes what the
// C++ model does.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include <opencv2/imgproc.hpp>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/images/frame_features.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/model/backbone_encoder.h"
#include "seqmatchnet/model/cnn_encoder.h"
#include "seqmatchnet/model/export_image.h"
#include "seqmatchnet/model/image_encoders.h"
#include "seqmatchnet/model/pixel_input.h"
#include "seqmatchnet/train/augment.h"
#include "seqmatchnet/model/checkpoint.h"
#include "seqmatchnet/train/loss.h"
#include "seqmatchnet/train/step_frames.h"
#include "seqmatchnet/train/training_set.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace image_model_test {

namespace fs = std::filesystem;

using test::random_pixels;

// A traversal of those pixels along a line (position = frame index), one sequence.
Traversal pixel_traversal(const std::string& name, const torch::Tensor& pixels) {
  const int64_t n = pixels.size(0);
  Matrix<double> positions(n, 1);
  for (int64_t i = 0; i < n; ++i) positions(i, 0) = static_cast<double>(i);
  Traversal t = make_traversal(name, patchnorm_of_pixels(pixels, 4, name), positions, Matrix<int64_t>());
  t.pixels = pixels;
  return t;
}

CnnOptions small_cnn() {
  CnnOptions o;
  o.channels = {4, 8};
  return o;
}

// Triplets for windows of 3 frames: query q, positive q, negatives q + 6, q + 9.
std::vector<Triplet> triplets_for(const std::vector<int64_t>& queries) {
  std::vector<Triplet> out;
  for (int64_t q : queries) out.push_back({q, q, {q + 6, q + 9}});
  return out;
}

struct LossSetup {
  Traversal reference, query;
  TrainingSet set;
};

LossSetup loss_setup() {
  LossSetup s;
  s.reference = pixel_traversal("reference", random_pixels(24, 8, 16, 1, 1));
  s.query = pixel_traversal("query", random_pixels(24, 8, 16, 1, 2));
  s.set = make_training_set(s.reference, s.query, 3, 1.0, 4.0);
  return s;
}

std::vector<torch::Tensor> gradients_of(FrameEncoder model, const LossSetup& s, int64_t frames_per_pass) {
  model->zero_grad();
  StepFrames step;
  step.frames_per_pass = frames_per_pass;
  const torch::Tensor loss = batch_loss(model, s.set, triplets_for({2, 3, 4, 5, 8}), TripletMetric::kSeqMatch, 0.5,
                                        torch::kCPU, {1.0}, step);
  loss.backward();
  std::vector<torch::Tensor> grads;
  for (const torch::Tensor& p : model->parameters()) grads.push_back(p.grad().clone());
  return grads;
}

TEST(CnnEncoder, EmbedsPixelsToUnitVectorsOfTheFlattenedMap) {
  torch::manual_seed(1);
  CnnEncoder cnn(CnnOptions{}, 32, 64, 0);
  EXPECT_EQ(cnn->out_dim(), 128 * 4 * 8);  // three 2x2 poolings of 64x32, 128 channels
  EXPECT_EQ(cnn->input(), ModelInput::kPixels);
  const torch::Tensor d = cnn->forward(random_pixels(3, 32, 64));
  ASSERT_EQ(d.sizes(), (torch::IntArrayRef{3, 4096}));
  EXPECT_TRUE(torch::allclose(d.norm(2, 1), torch::ones({3}), 1e-5, 1e-6));
  // RGB frames become grey with OpenCV's weights: the same embedding as their grey version.
  const torch::Tensor rgb = random_pixels(2, 32, 64, 3, 9);
  torch::Tensor grey = torch::empty({2, 32, 64, 1}, torch::kUInt8);
  for (int64_t i = 0; i < 2; ++i) {
    const torch::Tensor frame = rgb[i].contiguous();
    cv::Mat in(32, 64, CV_8UC3, frame.data_ptr<uint8_t>()), out(32, 64, CV_8UC1, grey[i].data_ptr<uint8_t>());
    cv::cvtColor(in, out, cv::COLOR_RGB2GRAY);
  }
  EXPECT_LT((pixels_to_nchw(rgb, 1, "t") - pixels_to_nchw(grey, 1, "t")).abs().max().item<double>(), 0.51);
}

TEST(CnnEncoder, PoolingsAndHeadGiveTheirDimensions) {
  CnnOptions gem = small_cnn();
  gem.pooling = CnnPooling::kGem;
  EXPECT_EQ(CnnEncoder(gem, 8, 16, 0)->forward(random_pixels(2, 8, 16)).size(1), 8);
  CnnOptions vlad = small_cnn();
  vlad.pooling = CnnPooling::kNetVlad;
  vlad.clusters = 3;
  EXPECT_EQ(CnnEncoder(vlad, 8, 16, 0)->forward(random_pixels(2, 8, 16)).size(1), 24);
  EXPECT_EQ(CnnEncoder(small_cnn(), 8, 16, 5)->forward(random_pixels(2, 8, 16)).size(1), 5);
  EXPECT_TRUE(test::contains(test::error_of([] { CnnEncoder(CnnOptions{}, 4, 4, 0); }), "too small"));
  EXPECT_TRUE(test::contains(test::error_of([] { CnnEncoder(small_cnn(), 8, 16, 0)->forward(random_pixels(1, 8, 20)); }),
                       "built for 16x8"));
}

TEST(CnnEncoder, TheSequenceLossGradientReachesTheFirstConvolution) {
  const LossSetup s = loss_setup();
  torch::manual_seed(4);
  CnnEncoder cnn(small_cnn(), 8, 16, 0);
  const std::vector<torch::Tensor> grads = gradients_of(cnn, s, 1024);
  const torch::Tensor first = cnn->convs()[0]->weight.grad();
  ASSERT_TRUE(first.defined());
  EXPECT_GT(first.abs().sum().item<double>(), 1e-6);
}

TEST(StepFrames, MicroBatchesGiveTheOnePassGradient) {
  const LossSetup s = loss_setup();
  for (CnnPooling pooling : {CnnPooling::kFlatten, CnnPooling::kNetVlad}) {
    CnnOptions o = small_cnn();
    o.pooling = pooling;
    torch::manual_seed(5);
    CnnEncoder cnn(o, 8, 16, 6);
    const std::vector<torch::Tensor> whole = gradients_of(cnn, s, 1024);
    const std::vector<torch::Tensor> micro = gradients_of(cnn, s, 4);  // ~40 distinct frames in 10 passes
    ASSERT_EQ(whole.size(), micro.size());
    for (size_t i = 0; i < whole.size(); ++i) {
      EXPECT_GT(whole[i].abs().max().item<double>(), 0) << i;
      EXPECT_TRUE(torch::allclose(whole[i], micro[i], 1e-4, 1e-6))
          << choice_name(pooling) << " parameter " << i << ": max |diff| " << (whole[i] - micro[i]).abs().max().item<double>();
    }
  }
}

// A model with batch norm and dropout, to see what the second pass puts back.
class NormImpl : public FrameEncoderImpl {
 public:
  NormImpl() {
    conv = register_module("conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(1, 3, 3).padding(1)));
    norm = register_module("norm", torch::nn::BatchNorm2d(3));
    drop = register_module("drop", torch::nn::Dropout(0.3));
  }
  torch::Tensor forward(const torch::Tensor& frames) override {
    const torch::Tensor x = pixels_to_nchw(frames, 1, "norm") / 255.0;
    return l2_normalise(drop(norm(conv(x))).flatten(1));
  }
  ModelInput input() const override { return ModelInput::kPixels; }
  int64_t out_dim() const override { return 0; }
  ModelKind kind() const override { return ModelKind::kCnn; }
  ModelRecord record() const override { return {}; }
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d norm{nullptr};
  torch::nn::Dropout drop{nullptr};
};

TEST(StepFrames, TheSecondPassSeesTheFirstPassesBuffersAndRandomness) {
  const torch::Tensor inputs = random_pixels(10, 6, 6);
  const auto run = [&](int64_t per_pass) {
    torch::manual_seed(11);
    auto model = std::make_shared<NormImpl>();
    model->train();
    torch::manual_seed(12);
    const torch::Tensor out = embed_in_micro_batches(FrameEncoder(model), inputs, per_pass);
    const torch::Tensor target = torch::linspace(-1, 1, out.numel()).view_as(out);
    (out * target).sum().backward();
    return std::make_tuple(out.detach().clone(), model->norm->running_mean.clone(), model->conv->weight.grad().clone());
  };
  // Micro-batches of 4: the reference is the same three passes of 4, 4 and 2 frames done once
  // with gradient (what the first pass computes and the second recomputes).
  torch::manual_seed(11);
  auto reference = std::make_shared<NormImpl>();
  reference->train();
  torch::manual_seed(12);
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < 10; i += 4) parts.push_back(reference->forward(inputs.slice(0, i, i + 4)));
  const torch::Tensor out = torch::cat(parts);
  (out * torch::linspace(-1, 1, out.numel()).view_as(out)).sum().backward();
  const auto [micro_out, micro_mean, micro_grad] = run(4);
  EXPECT_TRUE(torch::allclose(micro_out, out.detach(), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(micro_mean, reference->norm->running_mean, 1e-6, 1e-7))
      << "running statistics updated twice?";
  EXPECT_TRUE(torch::allclose(micro_grad, reference->conv->weight.grad(), 1e-4, 1e-6));
}

TEST(Augment, IsAFixedFunctionOfSeedEpochTraversalAndFrame) {
  const torch::Tensor pixels = random_pixels(4, 8, 10);
  const torch::Tensor ids = torch::tensor({3, 7, 11, 20}, torch::kInt64);
  AugmentOptions o;
  EXPECT_TRUE(torch::equal(augment_frames(pixels, ids, o, 1, 1, AugmentTraversal::kQuery), pixels.to(torch::kFloat32)));
  o.brightness = 0.2;
  o.contrast = 0.3;
  o.shift = 2;
  const torch::Tensor a = augment_frames(pixels, ids, o, 1, 1, AugmentTraversal::kQuery);
  EXPECT_TRUE(torch::equal(a, augment_frames(pixels, ids, o, 1, 1, AugmentTraversal::kQuery)));
  EXPECT_FALSE(torch::equal(a, augment_frames(pixels, ids, o, 1, 2, AugmentTraversal::kQuery)));
  EXPECT_FALSE(torch::equal(a, augment_frames(pixels, ids, o, 2, 1, AugmentTraversal::kQuery)));
  EXPECT_FALSE(torch::equal(a, augment_frames(pixels, ids, o, 1, 1, AugmentTraversal::kReference)));
  // One frame's draw does not depend on which other frames share its batch.
  const torch::Tensor alone = augment_frames(pixels.slice(0, 2, 3), ids.slice(0, 2, 3), o, 1, 1, AugmentTraversal::kQuery);
  EXPECT_TRUE(torch::equal(alone[0], a[2]));
  EXPECT_FALSE(torch::equal(a, pixels.to(torch::kFloat32)));
}

struct ImageCheckpoint : test::TempFolderTest {
  ImageCheckpoint() : TempFolderTest("image_checkpoint_") {}
};

TEST_F(ImageCheckpoint, ACnnCheckpointRebuildsTheSameModel) {
  const torch::Tensor frames = random_pixels(5, 8, 16);
  for (CnnPooling pooling : {CnnPooling::kFlatten, CnnPooling::kGem, CnnPooling::kNetVlad}) {
    CnnOptions o = small_cnn();
    o.pooling = pooling;
    o.normalisation = CnnNormalisation::kMeanStd;
    torch::manual_seed(6);
    CnnEncoder cnn(o, 8, 16, 7);
    CheckpointState state;
    state.seq_len = 3;
    save_checkpoint(path("cnn.pt"), cnn, nullptr, state);
    LoadedCheckpoint loaded = load_model(path("cnn.pt"), torch::kCPU);
    EXPECT_EQ(loaded.record.kind, ModelKind::kCnn);
    EXPECT_EQ(loaded.record.in_dim, 8 * 16 * 1);
    EXPECT_EQ(loaded.record.out_dim, 7);
    EXPECT_TRUE(loaded.integrity.verified);
    ASSERT_EQ(loaded.model->input(), ModelInput::kPixels);
    cnn->eval();
    EXPECT_TRUE(torch::equal(loaded.model->forward(frames), cnn->forward(frames))) << choice_name(pooling);
    EXPECT_FALSE(loaded.transform());
  }
}

TEST_F(ImageCheckpoint, TheExportComputesWhatTheCnnDoes) {
  const torch::Tensor frames = random_pixels(6, 8, 16);
  CnnOptions o = small_cnn();
  o.pooling = CnnPooling::kGem;
  torch::manual_seed(8);
  CnnEncoder cnn(o, 8, 16, 5);
  cnn->eval();
  export_image_torchscript(cnn, 3, path("cnn_export.pt"));
  torch::jit::Module m = torch::jit::load(path("cnn_export.pt"));
  EXPECT_TRUE(m.run_method("verify").toBool());
  EXPECT_EQ(m.attr("kind").toStringRef(), "cnn");
  const torch::Tensor expected = cnn->forward(frames).detach();
  const torch::Tensor embedded = m.run_method("embed_pixels", frames).toTensor();
  EXPECT_TRUE(torch::allclose(embedded, expected, 1e-5, 1e-6));
  // forward() takes images as describe feeds them: RGB in [0, 1], ImageNet-normalised.
  const torch::Tensor mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({1, 3, 1, 1});
  const torch::Tensor std = torch::tensor({0.229f, 0.224f, 0.225f}).view({1, 3, 1, 1});
  const torch::Tensor images = (pixels_to_nchw(frames, 3, "t") / 255.0 - mean) / std;
  EXPECT_TRUE(torch::allclose(m.forward({images}).toTensor(), expected, 1e-4, 1e-5));
  const torch::Tensor d = m.run_method("match", embedded, embedded).toTensor();
  ASSERT_EQ(d.sizes(), (torch::IntArrayRef{6, 6}));
  EXPECT_LT(d.diagonal().abs().max().item<double>(), 1e-3);
  // A flipped bit in a weight: verify() says so.
  torch::NoGradGuard no_grad;
  m.attr("conv0_weight").toTensor().view(-1)[0].add_(1e-3);
  EXPECT_FALSE(m.run_method("verify").toBool());
}

// The TorchScript backbones the describe tests use (tests/python/make_image_model.py).
struct Backbone : test::TempFolderTest {
  Backbone() : TempFolderTest("backbone_") {}
  bool make_models() { return test::write_python_image_models(dir()); }
};

TEST_F(Backbone, FreezesByPrefixTrainsTheRestAndReachesBatchNorm) {
  if (!make_models()) GTEST_SKIP() << "needs Debian's python3-torch to write the TorchScript backbones";
  const torch::Tensor frames = random_pixels(4, 8, 16, 3);
  BackboneOptions o;
  o.freeze = {"conv1"};
  o.head = ImageHead::kLinear;
  o.out_dim = 6;
  BackboneEncoder b(read_backbone_file(path("bn.pt")), "bn.pt", o, frames.slice(0, 0, 1));
  EXPECT_EQ(b->backbone_dim(), 16);
  EXPECT_EQ(b->out_dim(), 6);
  EXPECT_EQ(b->frozen_parameters(), 2);  // conv1.weight, conv1.bias
  const std::vector<torch::Tensor> trainable = trainable_parameters(*b);
  EXPECT_EQ(trainable.size(), b->parameters().size() - 2);
  b->train();
  EXPECT_TRUE(b->backbone().is_training());
  const torch::Tensor conv1 = b->backbone().attr("conv1").toModule().attr("weight").toTensor().clone();
  const torch::Tensor bn_mean = b->backbone().attr("bn1").toModule().attr("running_mean").toTensor().clone();
  torch::optim::SGD sgd(trainable, 0.1);
  const torch::Tensor d = b->forward(frames);
  (d * torch::linspace(-1, 1, d.numel()).view_as(d)).sum().backward();
  sgd.step();
  const torch::jit::Module& m = b->backbone();
  EXPECT_TRUE(torch::equal(m.attr("conv1").toModule().attr("weight").toTensor(), conv1)) << "a frozen layer moved";
  EXPECT_FALSE(torch::equal(m.attr("bn1").toModule().attr("running_mean").toTensor(), bn_mean))
      << "train() did not reach the TorchScript batch norm";
  b->eval();
  EXPECT_FALSE(b->backbone().is_training());

  // The checkpoint carries the backbone: it loads without the file, with the trained weights.
  save_checkpoint(path("ft.pt"), b, nullptr, CheckpointState{});
  fs::remove(path("bn.pt"));
  LoadedCheckpoint loaded = load_model(path("ft.pt"), torch::kCPU);
  EXPECT_EQ(loaded.record.kind, ModelKind::kImageModel);
  EXPECT_EQ(loaded.record.in_dim, 8 * 16 * 3);
  EXPECT_TRUE(torch::allclose(loaded.model->forward(frames), b->forward(frames), 1e-5, 1e-6));

  // And its export runs the fine-tuned backbone.
  export_image_torchscript(loaded.frame_encoder(), 3, path("ft_export.pt"));
  torch::jit::Module e = torch::jit::load(path("ft_export.pt"));
  EXPECT_TRUE(e.run_method("verify").toBool());
  EXPECT_TRUE(torch::allclose(e.run_method("embed_pixels", frames).toTensor(), b->forward(frames), 1e-5, 1e-6));
}

TEST_F(Backbone, ABadBackboneOrPrefixIsOneLine) {
  if (!make_models()) GTEST_SKIP() << "needs Debian's python3-torch to write the TorchScript backbones";
  const torch::Tensor frame = random_pixels(1, 8, 16, 3);
  BackboneOptions typo;
  typo.freeze = {"conv9"};
  EXPECT_TRUE(test::contains(test::error_of([&] { BackboneEncoder(read_backbone_file(path("bn.pt")), "bn.pt", typo, frame); }),
                       "model.freeze: 'conv9' starts no parameter name of bn.pt"));
  EXPECT_TRUE(test::contains(test::error_of([&] { BackboneEncoder(read_backbone_file(path("bad.pt")), "bad.pt", BackboneOptions{}, frame); }),
                       "expected [1, D]"));
  write_file("junk.pt", "not a model");
  EXPECT_TRUE(test::contains(test::error_of([&] { BackboneEncoder(read_backbone_file(path("junk.pt")), "junk.pt", BackboneOptions{}, frame); }),
                       "junk.pt: not a TorchScript module"));
  EXPECT_TRUE(test::contains(test::error_of([&] { read_backbone_file(path("none.pt")); }), "none.pt: image model not found"));
}

struct PixelFiles : test::TempFolderTest {
  PixelFiles() : TempFolderTest("pixel_files_") {}
};

TEST_F(PixelFiles, AnImageStackRoundTripsAndBadOnesAreNamed) {
  ImageStack s;
  s.frames = 3;
  s.height = 2;
  s.width = 4;
  s.channels = 3;
  for (int i = 0; i < 3 * 2 * 4 * 3; ++i) s.pixels.push_back(static_cast<uint8_t>(i * 7));
  write_npy_image_stack(path("rgb.npy"), s);
  const torch::Tensor t = read_pixel_tensor(path("rgb.npy"));
  ASSERT_EQ(t.sizes(), (torch::IntArrayRef{3, 2, 4, 3}));
  EXPECT_EQ(t[1][0][2][1].item<int64_t>(), static_cast<uint8_t>(((1 * 2 + 0) * 4 * 3 + 2 * 3 + 1) * 7));
  s.channels = 1;
  s.pixels.resize(3 * 2 * 4);
  write_npy_image_stack(path("grey.npy"), s);
  EXPECT_EQ(read_pixel_tensor(path("grey.npy")).sizes(), (torch::IntArrayRef{3, 2, 4, 1}));
  write_npy(path("float.npy"), MatrixView<float>(2, 2, std::vector<float>(4, 1.0f).data()));
  EXPECT_TRUE(test::contains(test::error_of([&] { read_pixel_tensor(path("float.npy")); }),
                       "float.npy: expected a uint8 image stack [N, H, W] or [N, H, W, 3], found dtype '<f4'"));
}

TEST(PatchNormOfPixels, EqualsTheFrameFeatureOfEachFrame) {
  const torch::Tensor pixels = random_pixels(3, 16, 32);
  const torch::Tensor d = patchnorm_of_pixels(pixels, 8, "p");
  for (int64_t i = 0; i < 3; ++i) {
    const torch::Tensor frame = pixels[i].contiguous();
    const std::vector<float> expected =
        patchnorm_descriptor(cv::Mat(16, 32, CV_8UC1, frame.data_ptr<uint8_t>()), PatchNormGeometry{32, 16, 8});
    EXPECT_TRUE(torch::equal(d[i], torch::tensor(expected)));
  }
  EXPECT_TRUE(test::contains(test::error_of([&] { patchnorm_of_pixels(pixels, 5, "p.npy"); }), "p.npy: 32x16 pixels"));
}

}  // namespace image_model_test
}  // namespace seqmatchnet
