#pragma once
// `seqmatchnet bench --images DIR [--image-model M.pt]`: where the time of `describe` goes.
// Rows, each over every image of DIR (a folder, a .txt list or a video) and reported as
// images per second: decoding alone (the pipeline's threads, rows of nothing), decoding with
// the built-in patchnorm, and with a model: the model's forward passes alone (on batches
// decoded beforehand) in fp32, and in bf16 too where bf16 is native or asked for (LibTorch's
// autocast), and the whole describe in options.precision, whose rate should be the model's when
// decoding overlaps it.

#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/data/images/describe_options.h"

namespace seqmatchnet {

struct DescribeBenchRow {
  std::string what;
  int64_t images = 0;
  double seconds = 0;
  double images_per_second() const { return seconds > 0 ? static_cast<double>(images) / seconds : 0; }
};

struct DescribeBenchReport {
  std::string images;
  int threads = 0;
  std::vector<DescribeBenchRow> rows;
  std::string format() const;
};

// `options` selects the model (options.model) and the sizes; patchnorm uses options.size (64 x
// 32 when empty).
DescribeBenchReport run_describe_benchmark(const std::string& images, const DescribeOptions& options,
                                           const torch::Device& device, int threads);

}  // namespace seqmatchnet
