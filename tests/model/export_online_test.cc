// The exports' trailing-window methods (model/export_online.h): a robot that loads an export and
// feeds it its frames one at a time gets OnlineLocalizer's numbers (what `match --online` and
// `localize --search global` run), bit for bit, on every frame of a real drive (the repository's
// Nordland frames), from C++ (torch::jit::load) and from Python (Debian's python3-torch). Window
// models (smoothing, delta, seqnet) compare the query's last seq_len frames with the map's
// trailing windows. An export written without these methods still loads as before.

#include <gtest/gtest.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/traversal.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/model/cnn_encoder.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/export_image.h"
#include "seqmatchnet/model/export_sequence.h"
#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/runtime/precision.h"
#include "tests/support/nordland_descriptors.h"
#include "tests/support/tensor_helpers.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

const fs::path kNordland = test::nordland_folder();
constexpr float kInf = std::numeric_limits<float>::infinity();

bool have_python_torch() { return std::system("/usr/bin/python3 -c 'import torch, numpy' >/dev/null 2>&1") == 0; }

c10::List<double> velocity_list(const std::vector<double>& v) { return c10::List<double>(v); }

// The robot's side of a drive: query frames [M, D'] one at a time, each scored by the export
// with the window of the last seq_len frames (restarted at every query sequence bound), beside an
// OnlineLocalizer fed the same frames. Checks that every frame's scores are the localiser's, bit
// for bit, and with them its best match and distance; returns the frames compared.
int64_t walk_drive(torch::jit::Module& m, const torch::Tensor& map, const torch::Tensor& map_bounds,
                   const torch::Tensor& query, const torch::Tensor& query_bounds, const std::vector<double>& velocities,
                   bool whole_map) {
  const int64_t seq_len = m.attr("seq_len").toInt();
  OnlineLocalizer localizer(map, map_bounds, seq_len, velocities);
  const auto qb = query_bounds.accessor<int64_t, 2>();
  std::deque<torch::Tensor> rows;  // frame_distances of the window's frames, oldest first
  int64_t window_start = 0, compared = 0;
  for (int64_t t = 0; t < query.size(0); ++t) {
    if (t > 0 && qb[t][0] == t) {
      localizer.reset();
      window_start = t;
      rows.clear();
    }
    const OnlineMatch expected = localizer.localize(query[t], 1);
    const torch::Tensor window = query.slice(0, std::max(window_start, t - seq_len + 1), t + 1);
    const torch::Tensor scores =
        whole_map ? m.run_method("match_online", map, window).toTensor()
                  : m.run_method("match_online_bounded", map, window, map_bounds, velocity_list(velocities)).toTensor();
    EXPECT_EQ(window.size(0), expected.window) << "frame " << t;
    if (!torch::equal(scores, localizer.scores())) {
      ADD_FAILURE() << "frame " << t << ": scores differ from OnlineLocalizer's by up to "
                    << (scores - localizer.scores()).abs().nan_to_num(0).max().item<double>();
      return compared;
    }
    const auto [best, at] = torch::topk(scores, 1, 0, /*largest=*/false);
    EXPECT_EQ(at.item<int64_t>(), expected.indices[0].item<int64_t>()) << "frame " << t;
    EXPECT_EQ(best.item<float>(), expected.distances[0].item<float>()) << "frame " << t;
    // The incremental form: one frame_distances row per arriving frame, the last seq_len kept.
    rows.push_back(m.run_method("frame_distances", map, query[t]).toTensor());
    if (static_cast<int64_t>(rows.size()) > seq_len) rows.pop_front();
    const torch::Tensor bounds = whole_map ? m.run_method("whole_map_bounds", map.size(0)).toTensor() : map_bounds;
    const torch::Tensor from_rows =
        m.run_method("match_online_distances", torch::stack(std::vector<torch::Tensor>(rows.begin(), rows.end())),
                     bounds, velocity_list(velocities))
            .toTensor();
    if (!torch::equal(from_rows, scores)) {
      ADD_FAILURE() << "frame " << t << ": match_online_distances differs from match_online";
      return compared;
    }
    ++compared;
  }
  return compared;
}

class OnlineExport : public test::TempFolderTest {
 protected:
  OnlineExport() : TempFolderTest("seqmatchnet_online_export_") {}
};

class NordlandOnlineExport : public OnlineExport {};

// Summer is the map, winter the drive: all 1800 frames, seq_len 5, a random transform 2048 -> 256.
// The map is three sequences, the first shorter than the window (its frames score +inf), and the
// drive two, so that the window restarts in the middle.
TEST_F(NordlandOnlineExport, TransformScoresEveryFrameAsOnlineLocalizer) {
  const ProductPrecisionScope fp32(Precision::kFp32);
  torch::manual_seed(29);
  export_torchscript(SeqMatchTransform(2048, 256), 5, path("model.pt"));
  torch::jit::Module m = torch::jit::load(path("model.pt"));
  const torch::NoGradGuard no_grad;
  const torch::Tensor summer = test::nordland_patchnorm("summer"), winter = test::nordland_patchnorm("winter");
  const torch::Tensor map = m.forward({summer}).toTensor();
  const torch::Tensor drive = m.forward({winter}).toTensor();
  ASSERT_EQ(map.size(0), 1800);
  const torch::Tensor map_bounds = test::bounds_of({3, 997, 800}), drive_bounds = test::bounds_of({900, 900});

  EXPECT_EQ(walk_drive(m, map, single_sequence_bounds(1800), drive, drive_bounds, {1.0}, /*whole_map=*/true), 1800);
  EXPECT_EQ(walk_drive(m, map, map_bounds, drive, drive_bounds, {0.8, 1.0, 1.25}, /*whole_map=*/false), 1800);

  // The short sequence has no window: +inf there, finite elsewhere.
  const torch::Tensor scores =
      m.run_method("match_online_bounded", map, drive.slice(0, 10, 15), map_bounds, velocity_list({1.0})).toTensor();
  EXPECT_TRUE(scores.slice(0, 0, 3).isinf().all().item<bool>());
  EXPECT_TRUE(scores.slice(0, 3).isfinite().all().item<bool>());

  if (!have_python_torch()) GTEST_SKIP() << "Debian's python3-torch / python3-numpy are not installed (C++ checked)";
  // Python: the same drive, the export's own forward() for the embeddings, its best match and
  // distance per frame against OnlineLocalizer's.
  OnlineLocalizer localizer(map, map_bounds, 5, {0.8, 1.0, 1.25});
  torch::Tensor indices = torch::empty({1800, 1}, torch::kLong), distances = torch::empty({1800, 1});
  const auto qb = drive_bounds.accessor<int64_t, 2>();
  for (int64_t t = 0; t < 1800; ++t) {
    if (t > 0 && qb[t][0] == t) localizer.reset();
    const OnlineMatch match = localizer.localize(drive[t], 1);
    indices[t] = match.indices;
    distances[t] = match.distances;
  }
  write_matrix(path("summer.npy"), to_float_matrix(summer));
  write_matrix(path("winter.npy"), to_float_matrix(winter));
  write_matrix(path("map_bounds.npy"), to_int64_matrix(map_bounds));
  write_matrix(path("drive_bounds.npy"), to_int64_matrix(drive_bounds));
  write_matrix(path("indices.npy"), to_int64_matrix(indices));
  write_matrix(path("distances.npy"), to_float_matrix(distances));
  const std::string cmd = "/usr/bin/python3 " SEQMATCHNET_SOURCE_DIR "/tests/python/check_online_export.py " +
                          path("model.pt") + " " + path("summer.npy") + " " + path("winter.npy") + " " +
                          path("map_bounds.npy") + " " +
                          path("drive_bounds.npy") + " 0.8,1.0,1.25 " + path("indices.npy") + " " +
                          path("distances.npy");
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

// An image model's export has the same methods over its own descriptors (forward's outputs).
TEST_F(NordlandOnlineExport, CnnExportScoresEveryFrameAsOnlineLocalizer) {
  const ProductPrecisionScope fp32(Precision::kFp32);
  CnnOptions o;
  o.channels = {4, 8};
  torch::manual_seed(30);
  CnnEncoder cnn(o, 32, 64, 64);
  cnn->eval();
  export_image_torchscript(cnn, 4, path("cnn.pt"));
  torch::jit::Module m = torch::jit::load(path("cnn.pt"));
  const torch::NoGradGuard no_grad;
  const auto embed = [&](const char* file) {
    const torch::Tensor pixels = read_pixel_tensor((kNordland / file).string()).slice(0, 300, 700);
    return m.run_method("embed_pixels", pixels).toTensor();
  };
  const torch::Tensor map = embed("summer_pixels.npy"), drive = embed("winter_pixels.npy");
  EXPECT_EQ(walk_drive(m, map, test::bounds_of({150, 250}), drive, single_sequence_bounds(400), {1.0, 1.5},
                       /*whole_map=*/false),
            400);
  EXPECT_EQ(walk_drive(m, map, single_sequence_bounds(400), drive, single_sequence_bounds(400), {1.0},
                       /*whole_map=*/true),
            400);
}

// A map shorter than the window: nothing fits, every score is +inf (as the localiser's).
TEST_F(OnlineExport, MapShorterThanTheWindowScoresInfinity) {
  export_torchscript(SeqMatchTransform(6, 6), 5, path("model.pt"));
  torch::jit::Module m = torch::jit::load(path("model.pt"));
  const torch::Tensor map = test::unit_rows(3, 6, 1), window = test::unit_rows(5, 6, 2);
  EXPECT_TRUE(m.run_method("match_online", map, window).toTensor().isinf().all().item<bool>());
  EXPECT_TRUE(m.run_method("match_online", map, window.slice(0, 0, 2)).toTensor().isfinite().all().item<bool>());
}

TEST_F(OnlineExport, BadArgumentsRaiseNamingTheMethodAndArgument) {
  export_torchscript(SeqMatchTransform(6, 4), 3, path("model.pt"));
  torch::jit::Module m = torch::jit::load(path("model.pt"));
  const torch::Tensor map = test::unit_rows(10, 4, 1), frames = test::unit_rows(4, 4, 2);
  const auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_TRUE(test::contains(message([&] { m.run_method("match_online", map, frames); }),
                             "match_online: window: expected 1 to seq_len frames"));
  EXPECT_TRUE(test::contains(message([&] { m.run_method("match_online", map, test::unit_rows(2, 6, 3)); }),
                             "match_online: window: expected [w, 4] query frames"));
  EXPECT_TRUE(test::contains(
      message([&] { m.run_method("match_online_bounded", map, frames.slice(0, 0, 2), torch::zeros({9, 2}, torch::kLong),
                                 velocity_list({1.0})); }),
      "match_online_distances: reference_bounds: expected [N, 2]"));
  EXPECT_TRUE(test::contains(
      message([&] { m.run_method("match_online_bounded", map, frames.slice(0, 0, 2), single_sequence_bounds(10),
                                 velocity_list({0.0})); }),
      "velocities: expected finite values > 0"));
  EXPECT_TRUE(test::contains(message([&] { m.run_method("frame_distances", map, frames); }),
                             "frame_distances: expected reference [N, D] and frame [D]"));
}

// The window of seq_len frames ending at e (or the first seq_len of e's sequence), as the test
// computes them: [N] int64 first frames, -1 where the sequence is shorter.
torch::Tensor trailing_starts(const torch::Tensor& bounds, int64_t seq_len) {
  const auto b = bounds.accessor<int64_t, 2>();
  std::vector<int64_t> out;
  for (int64_t e = 0; e < bounds.size(0); ++e) {
    out.push_back(b[e][1] - b[e][0] < seq_len ? -1 : std::max(e - seq_len + 1, b[e][0]));
  }
  return torch::tensor(out, torch::kLong);
}

// Window models: the map's trailing windows described once, each query window compared with them.
TEST_F(OnlineExport, WindowModelsCompareTrailingWindows) {
  torch::manual_seed(31);
  const torch::Tensor frames = torch::randn({30, 8}), query = torch::randn({12, 8});
  const torch::Tensor bounds = test::bounds_of({3, 15, 12});  // the first sequence is shorter than L = 4
  for (SequenceDescriptor model : {SequenceDescriptor(ModelKind::kSmoothing, 8, 0, 1, 4),
                                   SequenceDescriptor(ModelKind::kDelta, 8, 0, 1, 4),
                                   SequenceDescriptor(ModelKind::kSeqNet, 8, 6, 2, 4)}) {
    const std::string kind = choice_name(model->kind());
    const torch::NoGradGuard no_grad;
    export_sequence_torchscript(model, path(kind + ".pt"));
    torch::jit::Module m = torch::jit::load(path(kind + ".pt"));
    const torch::Tensor starts = trailing_starts(bounds, 4);
    const torch::Tensor expected_map = embed_windows(model, frames, starts, 4, torch::kCPU);
    const torch::Tensor map = m.run_method("describe_trailing", frames, bounds).toTensor();
    EXPECT_TRUE(torch::allclose(map, expected_map, 1e-5, 1e-6)) << kind;
    EXPECT_EQ(map.slice(0, 0, 3).abs().sum().item<float>(), 0.0f) << kind;  // no window: zeros
    // Rows of the second sequence near its start take its first window (frames 3..6).
    EXPECT_TRUE(torch::allclose(map[3], map[6], 1e-6, 1e-7)) << kind;
    EXPECT_FALSE(torch::allclose(map[6], map[7], 1e-3, 1e-3)) << kind;

    const torch::Tensor window = query.slice(0, 5, 9);
    const torch::Tensor q = model->forward(window.unsqueeze(0))[0];
    torch::Tensor expected = unit_distance_from_dot(torch::mv(expected_map, q));
    expected.slice(0, 0, 3).fill_(kInf);
    const torch::Tensor scores = m.run_method("match_online_bounded", map, window, bounds).toTensor();
    EXPECT_TRUE(torch::allclose(scores, expected, 1e-5, 1e-6)) << kind;
    EXPECT_TRUE(scores.slice(0, 0, 3).isinf().all().item<bool>()) << kind;
    // The window of frames 5..8 of the map itself is at distance 0 from map frame 8's.
    const torch::Tensor own = m.run_method("match_online_bounded", map, frames.slice(0, 5, 9), bounds).toTensor();
    EXPECT_EQ(own.argmin().item<int64_t>(), 8) << kind;
    EXPECT_LT(own[8].item<float>(), 1e-3) << kind;
    // Fewer than seq_len frames: no window yet, +inf everywhere.
    EXPECT_TRUE(m.run_method("match_online_bounded", map, window.slice(0, 0, 3), bounds).toTensor().isinf().all().item<bool>())
        << kind;
    // match_online: the map as one sequence.
    const torch::Tensor whole = m.run_method("describe_trailing", frames, single_sequence_bounds(30)).toTensor();
    const torch::Tensor one = m.run_method("match_online", whole, window).toTensor();
    EXPECT_TRUE(torch::allclose(one, unit_distance_from_dot(torch::mv(whole, q)), 1e-5, 1e-6)) << kind;
  }
}

// An export of before the trailing-window methods (here: the transform's forward() and match()
// alone, without checksums) still loads, embeds and matches, as `match --model` and `info` load it.
TEST_F(OnlineExport, ExportWithoutTheOnlineMethodsStillLoads) {
  torch::manual_seed(32);
  SeqMatchTransform model(6, 4);
  torch::jit::Module old("SeqMatchNetTransform");
  old.register_parameter("weight", model->linear()->weight.detach().clone(), false);
  old.register_parameter("bias", model->linear()->bias.detach().clone(), false);
  old.register_attribute("seq_len", c10::IntType::get(), int64_t{3});
  old.register_attribute("in_dim", c10::IntType::get(), int64_t{6});
  old.define(R"JIT(
def forward(self, x: Tensor) -> Tensor:
    y = torch.matmul(x, self.weight.t()) + self.bias
    return y / torch.clamp_min(torch.linalg_vector_norm(y, 2.0, [-1], True), 1e-12)

def match(self, reference: Tensor, query: Tensor) -> Tensor:
    return torch.cdist(self.forward(reference), self.forward(query))
)JIT");
  old.save(path("old.pt"));
  const TorchScriptTransform loaded(path("old.pt"));
  EXPECT_FALSE(loaded.metadata().verified);
  const torch::Tensor x = torch::randn({5, 6});
  const torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::allclose(loaded.embed(x), model->forward(x), 1e-5, 1e-6));
  EXPECT_EQ(inspect_export(path("old.pt")).metadata.seq_len, 3);
  EXPECT_FALSE(torch::jit::load(path("old.pt")).find_method("match_online"));
}

}  // namespace
}  // namespace seqmatchnet
