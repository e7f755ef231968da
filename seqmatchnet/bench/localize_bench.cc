#include "seqmatchnet/bench/localize_bench.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include "seqmatchnet/bench/tensor_memory.h"
#include "seqmatchnet/common/allocator.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "seqmatchnet/localize/map_model.h"
#include "seqmatchnet/localize/track_scorer.h"
#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/export_image.h"
#include "seqmatchnet/model/image_encoders.h"
#include "seqmatchnet/provenance/host_info.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

void LocalizeBenchOptions::check() const {
  if (map_frames.empty()) throw UserError("--localize-maps: expected at least one map size");
  for (int64_t n : map_frames) {
    if (n < 1000) throw UserError("--localize-maps: expected map sizes of 1000 frames or more, got " + std::to_string(n));
  }
  if (models.empty()) throw UserError("--localize-models: expected raw, transform or cnn");
  if (frames < 20) throw UserError("--localize-frames: expected 20 or more");
  if (!(global_seconds > 0)) throw UserError("--localize-seconds: expected a budget > 0");
  if (seq_len < 1) throw UserError("--seq-len: expected L >= 1");
}

namespace {

constexpr int kWidth = 64, kHeight = 32;

double percentile(std::vector<double> v, double share) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(share * static_cast<double>(v.size())))];
}

// MemAvailable of /proc/meminfo, bytes (0 when unknown).
int64_t available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  int64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  return 0;
}

// The frames a camera would give: the shared winter thumbnails, or random grey images.
std::vector<cv::Mat> query_images(const std::string& folder) {
  std::vector<cv::Mat> images;
  const std::string file = folder + "/winter_pixels.npy";
  if (fs::exists(file)) {
    const ImageStack stack = read_npy_image_stack(file);
    for (int64_t i = 100; i < std::min<int64_t>(stack.frames, 500); ++i) {
      const uint8_t* p = stack.pixels.data() + i * stack.height * stack.width * stack.channels;
      images.push_back(cv::Mat(static_cast<int>(stack.height), static_cast<int>(stack.width),
                               stack.channels == 1 ? CV_8UC1 : CV_8UC3, const_cast<uint8_t*>(p))
                           .clone());
    }
    return images;
  }
  cv::RNG rng(7);
  for (int i = 0; i < 400; ++i) {
    cv::Mat m(kHeight, kWidth, CV_8UC1);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    images.push_back(m);
  }
  return images;
}

// The model's export in `dir` and what a map of it says about its frames.
MapManifest model_manifest(LocalizeBenchModel model, const std::string& dir, int64_t seq_len, std::string* model_path) {
  MapManifest m;
  m.seq_len = seq_len;
  m.input.kind = MapInputKind::kPatchnorm;
  m.input.width = kWidth;
  m.input.height = kHeight;
  m.input.dim = m.dim = kWidth * kHeight;
  *model_path = "";
  if (model == LocalizeBenchModel::kRaw) return m;
  *model_path = (fs::path(dir) / (choice_name(model) + ".pt")).string();
  torch::manual_seed(5);
  if (model == LocalizeBenchModel::kTransform) {
    ModelOptions t;
    t.init = TransformInit::kRandom;
    export_torchscript(make_transform(t, m.input.dim), seq_len, *model_path);
    m.model = MapModelKind::kTransform;
    return m;
  }
  ModelOptions cnn;
  cnn.kind = ModelKind::kCnn;
  export_image_torchscript(make_image_encoder(cnn, torch::zeros({1, kHeight, kWidth, 1}, torch::kUInt8)), seq_len,
                           *model_path);
  const ExportFacts facts = read_export_facts(*model_path);
  m.model = MapModelKind::kCnn;
  m.input.kind = MapInputKind::kPixels;
  m.input.channels = facts.channels;
  m.input.dim = facts.in_dim;
  m.dim = facts.out_dim;
  return m;
}

// n random unit rows of `dim`, filled in chunks (no second n x dim temporary).
torch::Tensor random_map(int64_t n, int64_t dim) {
  torch::Tensor map = torch::empty({n, dim}, torch::kFloat32);
  torch::manual_seed(11);
  for (int64_t i = 0; i < n; i += 65536) {
    const int64_t end = std::min(n, i + 65536);
    map.slice(0, i, end).copy_(l2_normalise(torch::randn({end - i, dim})));
  }
  return map;
}

std::shared_ptr<LoadedMap> synthetic_map(const MapManifest& manifest, const std::string& model_path, int64_t n) {
  auto map = std::make_shared<LoadedMap>();
  map->dir = "bench";
  map->manifest = manifest;
  map->manifest.frames = n;
  map->manifest.position_dims = 1;
  map->manifest.radius = 2;
  map->model_path = model_path;
  map->descriptors = random_map(n, manifest.dim);
  map->positions = torch::arange(n, torch::kFloat64).unsqueeze(1);
  map->seq_bounds = single_sequence_bounds(n);
  map->names.reserve(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) map->names.push_back(std::to_string(i));
  return map;
}

// Milliseconds one call of `f` takes.
template <typename F>
double elapsed_ms(F f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return 1000.0 * seconds_since(start);
}

}  // namespace

LocalizeBenchReport run_localize_benchmark(const LocalizeBenchOptions& o) {
  o.check();
  track_tensor_memory();
  LocalizeBenchReport report;
  report.cpu = host_info().cpu + " (bf16 instructions: " + cpu_bf16_features().flags() + ")";
  report.threads = torch::get_num_threads();
  const Precision precision = resolve_precision(o.precision, torch::kCPU);
  report.precision = choice_name(precision);
  const std::string nordland = o.nordland.empty() ? "../shared/data/nordland-64x32" : o.nordland;
  const std::vector<cv::Mat> images = query_images(nordland);
  const fs::path dir = fs::temp_directory_path() / fmt::format("seqmatchnet-bench-localize-{}", std::random_device{}());
  fs::create_directories(dir);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } cleanup{dir};

  for (const LocalizeBenchModel model : o.models) {
    std::string model_path;
    const MapManifest manifest = model_manifest(model, dir.string(), o.seq_len, &model_path);
    MapModel embedder(manifest, model_path, precision);
    for (const int64_t n : o.map_frames) {
      LocalizeBenchRow base;
      base.model = model;
      base.map_frames = n;
      base.dim = manifest.dim;
      // The map, the OnlineLocalizer's [L, N] ring and its int64 + bool border table per window length.
      const int64_t need = n * (manifest.dim * 4 + o.seq_len * (4 + 9) + 8 + 16 + 32);
      release_free_memory();  // the previous map's, which the heap keeps for reuse otherwise
      const int64_t available = available_memory();
      if (available > 0 && need + (int64_t{2} << 30) > available) {  // 2 GiB left for the rest
        for (const char* search : {"track", "global"}) {
          LocalizeBenchRow row = base;
          row.search = search;
          row.note = fmt::format("not run: needs {:.1f} GiB, {:.1f} GiB available", need / 1073741824.0,
                                 available / 1073741824.0);
          report.rows.push_back(row);
        }
        spdlog::warn("bench --localize: {} map of {} frames skipped ({})", choice_name(model), n, report.rows.back().note);
        continue;
      }
      spdlog::info("bench --localize: {} map of {} frames ({}-D)", choice_name(model), n, manifest.dim);
      const size_t before = tensor_bytes_now();
      const std::shared_ptr<LoadedMap> map = synthetic_map(manifest, model_path, n);
      const torch::Tensor query = map->descriptors[n / 2].clone();
      for (const SearchMode search : {SearchMode::kTrack, SearchMode::kGlobal}) {
        LocalizeBenchRow row = base;
        row.search = choice_name(search);
        LocalizerOptions lo;
        lo.search = search;
        lo.threshold = 1.0;  // every match accepted: localised from the first frame on
        lo.precision = precision;
        Localizer localizer(map, lo);
        if (search == SearchMode::kGlobal) row.memory_mib = static_cast<double>(tensor_bytes_now() - before) / 1048576.0;
        // The frame's embedding and the product over the frames this search reads, timed between
        // the frames so that all see the machine as it is then (a busy CPU's speed drifts).
        torch::Tensor searched = map->descriptors;
        if (search == SearchMode::kTrack) {
          const TrackScorer scorer(map->descriptors, map->seq_bounds, o.seq_len, map->manifest.velocities);
          searched = map->descriptors.slice(0, n / 2, std::min<int64_t>(n, n / 2 + 2 * lo.track_window + 1 + scorer.reach()));
        }
        row.searched = searched.size(0);
        std::vector<double> latency, forward, matvec;
        double spent = 0;
        for (int64_t i = 0; i < o.frames + o.seq_len; ++i) {
          const cv::Mat& image = images[static_cast<size_t>(i) % images.size()];
          const LocalizedFrame r = localizer.localize_image(image, "q");
          if (i < o.seq_len) continue;  // the window filling up
          latency.push_back(r.latency_ms);
          forward.push_back(elapsed_ms([&] { embedder.embed(embedder.input_of(image).unsqueeze(0)); }));
          matvec.push_back(elapsed_ms([&] { torch::mv(searched, query); }));
          spent += (r.latency_ms + forward.back() + matvec.back()) / 1000.0;
          if (search == SearchMode::kGlobal && spent > o.global_seconds && latency.size() >= 10) break;
        }
        row.frames = static_cast<int64_t>(latency.size());
        row.median_ms = percentile(latency, 0.5);
        row.p95_ms = percentile(latency, 0.95);
        row.forward_ms = percentile(forward, 0.5);
        row.matvec_ms = percentile(matvec, 0.5);
        report.rows.push_back(row);
      }
    }
  }
  return report;
}

std::string LocalizeBenchReport::format() const {
  std::string s = fmt::format("bench --localize: {}, {} threads, models in {}\n\n", cpu, threads, precision);
  s += "| model | map frames | D' | search | frames | median ms | p95 ms | forward ms | searched | matvec ms | memory MiB |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::pair<LocalizeBenchModel, std::string>, std::vector<const LocalizeBenchRow*>> by_mode;
  for (const LocalizeBenchRow& r : rows) {
    if (r.frames == 0) {
      s += fmt::format("| {} | {} | {} | {} | {} |||||||\n", choice_name(r.model), r.map_frames, r.dim, r.search, r.note);
      continue;
    }
    s += fmt::format("| {} | {} | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {} | {:.3f} | {} |\n", choice_name(r.model),
                     r.map_frames, r.dim, r.search, r.frames, r.median_ms, r.p95_ms, r.forward_ms, r.searched, r.matvec_ms,
                     r.search == "global" ? fmt::format("{:.0f}", r.memory_mib) : std::string(""));
    by_mode[{r.model, r.search}].push_back(&r);
  }
  s += "\nGoals:\n";
  for (const auto& [key, list] : by_mode) {
    const auto& [model, search] = key;
    if (search == "track" && list.size() > 1) {
      s += fmt::format("- {} tracking, {} frames against {}: {:.2f}x the median (goal: within 1.5x)\n", choice_name(model),
                       list.back()->map_frames, list.front()->map_frames, list.back()->median_ms / list.front()->median_ms);
    }
    if (search == "global") {
      for (const LocalizeBenchRow* r : list) {
        s += fmt::format("- {} global, {} frames: {:.2f}x the matvec, {:.2f}x forward + matvec (goal: within 1.2x)\n",
                         choice_name(model), r->map_frames, r->median_ms / r->matvec_ms,
                         r->median_ms / (r->forward_ms + r->matvec_ms));
      }
    }
    if (search == "track") {
      for (const LocalizeBenchRow* r : list) {
        s += fmt::format("- {} tracking, {} frames: 95th percentile {:.2f} ms, {} a 30 Hz camera's 33.3 ms\n",
                         choice_name(model), r->map_frames, r->p95_ms, r->p95_ms <= 1000.0 / 30 ? "within" : "beyond");
      }
    }
  }
  return s;
}

}  // namespace seqmatchnet
