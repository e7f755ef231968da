#pragma once
// The Nordland frames' raw descriptors as the product derives them from the repository's pixels:
// patch normalisation with 8-pixel patches, [1800, 2048] float32, bit for bit the published
// *_patchnorm.npy (tests/data/nordland_frames_test.cc holds that), so that tests on real
// descriptors run in every clone.

#include <torch/torch.h>

#include <string>

#include "seqmatchnet/data/dataset.h"
#include "tests/support/nordland_traversal.h"

namespace seqmatchnet {
namespace test {

// `season`: summer or winter.
inline torch::Tensor nordland_patchnorm(const std::string& season) {
  const std::string pixels = (nordland_folder() / (season + "_pixels.npy")).string();
  return patchnorm_of_pixels(read_pixel_tensor(pixels), 8, pixels);
}

}  // namespace test
}  // namespace seqmatchnet
