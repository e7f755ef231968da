#include "seqmatchnet/bench/describe_bench.h"

#include <chrono>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "seqmatchnet/common/stopwatch.h"
#include "seqmatchnet/data/images/frame_pipeline.h"
#include "seqmatchnet/model/image_descriptors.h"
#include "seqmatchnet/model/image_model.h"
#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

namespace {

// Runs the pipeline through with `row`, returning the images decoded and the seconds taken.
DescribeBenchRow time_pipeline(const std::string& what, const ImageSource& source, int threads, int64_t batch,
                               const FramePipeline::RowFunction& row) {
  FramePipelineOptions o;
  o.threads = threads;
  o.batch = batch;
  const auto start = std::chrono::steady_clock::now();
  FramePipeline pipeline(source, o, row);
  FrameBatch b;
  DescribeBenchRow r{what};
  while (pipeline.next(b)) r.images += static_cast<int64_t>(b.frames.size());
  r.seconds = seconds_since(start);
  return r;
}

}  // namespace

std::string DescribeBenchReport::format() const {
  std::ostringstream s;
  s << fmt::format("describe bench: {} ({} decoding threads, {} LibTorch threads)\n", images, threads,
                   torch::get_num_threads());
  s << fmt::format("{:<60} {:>8} {:>10} {:>10}\n", "step", "images", "seconds", "images/s");
  for (const DescribeBenchRow& r : rows)
    s << fmt::format("{:<60} {:>8} {:>10.2f} {:>10.1f}\n", r.what, r.images, r.seconds, r.images_per_second());
  return s.str();
}

DescribeBenchReport run_describe_benchmark(const std::string& images, const DescribeOptions& options,
                                           const torch::Device& device, int threads) {
  DescribeBenchReport report;
  report.images = images;
  report.threads = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  const ImageSource source = open_image_source(images, options.every_nth);
  report.rows.push_back(time_pipeline("decode only", source, threads, 256, [](const cv::Mat&) { return std::vector<float>{}; }));
  DescribeOptions patchnorm = options;
  patchnorm.method = DescribeMethod::kPatchNorm;
  if (options.method == DescribeMethod::kModel) patchnorm.size.clear();  // the model's size is not patchnorm's
  const PatchNormGeometry g = patchnorm.patchnorm_geometry();
  report.rows.push_back(time_pipeline(fmt::format("decode + patchnorm {}x{}, patches of {}", g.width, g.height, g.patch),
                                      source, threads, 256, [g](const cv::Mat& im) { return patchnorm_descriptor(im, g); }));
  if (options.method != DescribeMethod::kModel) return report;

  // The model alone: its forward passes over batches decoded and prepared beforehand.
  const ModelInputOptions input = options.model_input_options();
  FramePipelineOptions o;
  o.threads = decoding_threads(DescribeMethod::kModel, threads);
  o.batch = options.batch;
  o.same_size = options.size.empty();
  o.queue_batches = 1 << 20;  // everything ahead: decoding is done before the clock starts
  std::vector<torch::Tensor> batches;
  {
    FramePipeline pipeline(source, o, [input](const cv::Mat& im) { return model_input(im, input); });
    FrameBatch b;
    while (pipeline.next(b)) {
      const int64_t n = static_cast<int64_t>(b.frames.size());
      const int64_t w = options.size.empty() ? b.width : options.size[0], h = options.size.empty() ? b.height : options.size[1];
      batches.push_back(torch::from_blob(b.values.data(), {n, 3, h, w}, torch::kFloat32).clone());
    }
  }
  // fp32, and bf16 where it is native (auto picks it) or asked for by name.
  std::vector<Precision> precisions = {Precision::kFp32};
  const bool bf16 = options.precision == Precision::kBf16 || resolve_precision(Precision::kAuto, device) == Precision::kBf16;
  if (bf16 && options.precision != Precision::kFp32) precisions.push_back(Precision::kBf16);
  for (Precision precision : precisions) {
    ImageModel model(options.model, device, precision);
    if (!batches.empty()) model.describe(batches.front(), "the bench");  // the first pass profiles the graph: not timed
    DescribeBenchRow alone{
        fmt::format("model forward only ({}, batches of {}, {})", options.model, options.batch, choice_name(precision))};
    const auto start = std::chrono::steady_clock::now();
    for (const torch::Tensor& b : batches) {
      model.describe(b, "the bench");
      alone.images += b.size(0);
    }
    alone.seconds = seconds_since(start);
    report.rows.push_back(alone);
  }
  batches.clear();

  const ImageDescriptors d = describe_images(images, options, device, threads);
  report.rows.push_back({fmt::format("describe ({} decoding thread(s) overlapped with the model, {})",
                                    decoding_threads(DescribeMethod::kModel, threads), choice_name(d.precision)),
                        static_cast<int64_t>(d.frames.size()), d.seconds});
  return report;
}

}  // namespace seqmatchnet
