#include "seqmatchnet/model/image_descriptors.h"

#include <algorithm>
#include <chrono>
#include <thread>
#include <filesystem>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <opencv2/imgproc.hpp>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/io/hdf5_file.h"
#include "seqmatchnet/data/images/frame_pipeline.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/model/image_model.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

// The output's file without its extension: "out/x.npy" -> "out/x", "r.h5:/d" -> "r".
std::string output_stem(const std::string& spec) {
  const std::optional<Hdf5Spec> h5 = parse_hdf5_spec(spec);
  const fs::path file(h5 ? h5->file : spec);
  return (file.parent_path() / file.stem()).string();
}

FramePipeline::RowFunction row_function(const DescribeOptions& o) {
  if (o.method == DescribeMethod::kPatchNorm) {
    const PatchNormGeometry g = o.patchnorm_geometry();
    return [g](const cv::Mat& image) { return patchnorm_descriptor(image, g); };
  }
  const ModelInputOptions input = o.model_input_options();
  return [input](const cv::Mat& image) { return model_input(image, input); };
}

}  // namespace

int decoding_threads(DescribeMethod method, int64_t threads) {
  const int cores = static_cast<int>(threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency()));
  // With a model, LibTorch already uses every core; decoding is a small share of the work (a
  // 640x480 JPEG decodes ~8x faster than a four-layer CNN describes it), and as many decoders as
  // cores would only take the cores from the model: a quarter of them, at least one.
  return method == DescribeMethod::kModel ? std::max(1, cores / 4) : cores;
}

ImageDescriptors describe_images(const std::string& images, const DescribeOptions& o, const torch::Device& device,
                                 int64_t threads) {
  o.check("describe");
  const auto start = std::chrono::steady_clock::now();
  const ImageSource source = open_image_source(images, o.every_nth);
  ImageDescriptors out;
  out.kind = source.kind;
  std::optional<ImageModel> model;
  if (o.method == DescribeMethod::kModel) {
    out.precision = resolve_precision(o.precision, device);
    model.emplace(o.model, device, out.precision);  // a bad model fails before decoding
  }
  FramePipelineOptions pipeline_options;
  pipeline_options.batch = o.method == DescribeMethod::kModel ? o.batch : 256;
  pipeline_options.threads = decoding_threads(o.method, threads);
  pipeline_options.same_size = o.method == DescribeMethod::kModel && o.size.empty();
  FramePipeline pipeline(source, pipeline_options, row_function(o));
  std::vector<torch::Tensor> parts;
  Progress progress("describe " + images, pipeline.expected_frames(), "images");
  FrameBatch batch;
  while (pipeline.next(batch)) {
    const int64_t n = static_cast<int64_t>(batch.frames.size());
    torch::Tensor rows = torch::from_blob(batch.values.data(), {n, batch.row_size}, torch::kFloat32).clone();
    if (model) {
      const int64_t width = o.size.empty() ? batch.width : o.size[0], height = o.size.empty() ? batch.height : o.size[1];
      rows = model->describe(rows.view({n, 3, height, width}), batch.frames.front().name);
    }
    parts.push_back(rows);
    for (FrameRef& f : batch.frames) out.frames.push_back(std::move(f));
    progress.advance(n);
  }
  out.descriptors = torch::cat(parts, 0).contiguous();
  out.seconds = seconds_since(start);
  progress.finish();
  spdlog::info("described {} images in {:.1f} s ({:.1f} images/s): [{}, {}] {} descriptors", out.frames.size(), out.seconds,
               static_cast<double>(out.frames.size()) / std::max(out.seconds, 1e-9), out.descriptors.size(0),
               out.descriptors.size(1),
               o.method == DescribeMethod::kModel ? o.model + " (" + choice_name(out.precision) + ")" : std::string("patchnorm"));
  return out;
}

ImageDescriptors describe_pixels(const std::string& pixels, const DescribeOptions& o, const torch::Device& device) {
  o.check("describe");
  const auto start = std::chrono::steady_clock::now();
  const ImageStack stack = read_npy_image_stack(pixels);
  ImageDescriptors out;
  out.kind = ImageSourceKind::kList;  // rows of one file: names, no video times
  std::optional<ImageModel> model;
  if (o.method == DescribeMethod::kModel) {
    out.precision = resolve_precision(o.precision, device);
    model.emplace(o.model, device, out.precision);
  }
  const FramePipeline::RowFunction row = row_function(o);
  const int h = static_cast<int>(stack.height), w = static_cast<int>(stack.width);
  const int64_t frame_bytes = stack.height * stack.width * stack.channels;
  const int64_t batch = o.method == DescribeMethod::kModel ? o.batch : 256;
  std::vector<int64_t> kept;
  for (int64_t i = 0; i < stack.frames; i += o.every_nth) kept.push_back(i);
  std::vector<torch::Tensor> parts;
  Progress progress("describe " + pixels, static_cast<int64_t>(kept.size()), "images");
  for (size_t first = 0; first < kept.size(); first += static_cast<size_t>(batch)) {
    const size_t n = std::min(kept.size() - first, static_cast<size_t>(batch));
    std::vector<std::vector<float>> rows(n);
    at::parallel_for(0, static_cast<int64_t>(n), 1, [&](int64_t b, int64_t e) {
      for (int64_t r = b; r < e; ++r) {
        const int64_t i = kept[first + static_cast<size_t>(r)];
        const cv::Mat frame(h, w, stack.channels == 3 ? CV_8UC3 : CV_8UC1,
                            const_cast<uint8_t*>(stack.pixels.data() + i * frame_bytes));
        cv::Mat image = frame;
        if (stack.channels == 3) cv::cvtColor(frame, image, cv::COLOR_RGB2BGR);  // the row functions take OpenCV's BGR
        rows[static_cast<size_t>(r)] = row(image);
      }
    });
    const auto row_size = static_cast<int64_t>(rows.front().size());
    torch::Tensor values = torch::empty({static_cast<int64_t>(n), row_size}, torch::kFloat32);
    for (size_t r = 0; r < n; ++r) std::copy(rows[r].begin(), rows[r].end(), values[static_cast<int64_t>(r)].data_ptr<float>());
    if (model) {
      const int64_t width = o.size.empty() ? w : o.size[0], height = o.size.empty() ? h : o.size[1];
      values = model->describe(values.view({static_cast<int64_t>(n), 3, height, width}), pixels);
    }
    parts.push_back(values);
    for (size_t r = 0; r < n; ++r) {
      const int64_t i = kept[first + r];
      out.frames.push_back(FrameRef{pixels + "#" + std::to_string(i), "", -1});
    }
    progress.advance(static_cast<int64_t>(n));
  }
  if (parts.empty()) throw UserError(pixels + ": holds no frames");
  out.descriptors = torch::cat(parts, 0).contiguous();
  out.seconds = seconds_since(start);
  progress.finish();
  return out;
}

ImageStack decode_image_pixels(const std::string& images, const DescribeOptions& o, int64_t channels) {
  const ImageSource source = open_image_source(images, o.every_nth);
  FramePipelineOptions pipeline_options;
  pipeline_options.batch = 256;
  pipeline_options.threads = decoding_threads(DescribeMethod::kPatchNorm, 0);
  pipeline_options.same_size = o.size.empty();
  const int width = o.size.empty() ? 0 : static_cast<int>(o.size[0]), height = o.size.empty() ? 0 : static_cast<int>(o.size[1]);
  const int c = static_cast<int>(channels);
  FramePipeline pipeline(source, pipeline_options,
                         [width, height, c](const cv::Mat& image) { return thumbnail_pixels(image, width, height, c); });
  ImageStack stack;
  stack.channels = channels;
  Progress progress("decode " + images, pipeline.expected_frames(), "images");
  FrameBatch batch;
  while (pipeline.next(batch)) {
    stack.height = height > 0 ? height : batch.height;
    stack.width = width > 0 ? width : batch.width;
    stack.frames += static_cast<int64_t>(batch.frames.size());
    for (float v : batch.values) stack.pixels.push_back(static_cast<uint8_t>(v));
    progress.advance(static_cast<int64_t>(batch.frames.size()));
  }
  progress.finish();
  return stack;
}

std::string names_file_for(const std::string& spec) { return output_stem(spec) + "_names.txt"; }
std::string frames_file_for(const std::string& spec) { return output_stem(spec) + "_frames.csv"; }

void write_image_descriptors(const std::string& spec, const ImageDescriptors& d) {
  const torch::Tensor t = d.descriptors.to(torch::kCPU, torch::kFloat32).contiguous();
  write_matrix(spec, MatrixView<float>(t.size(0), t.size(1), t.data_ptr<float>()));
  std::ostringstream names;
  for (const FrameRef& f : d.frames) names << f.name << "\n";
  write_text_file(names_file_for(spec), names.str());
  if (d.kind != ImageSourceKind::kVideo) return;
  std::ostringstream frames;
  frames << "frame,seconds\n";
  for (const FrameRef& f : d.frames) frames << fmt::format("{},{:.6f}\n", f.video_frame, f.seconds);
  write_text_file(frames_file_for(spec), frames.str());
}

}  // namespace seqmatchnet
