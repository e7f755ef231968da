// The Nordland frames the repository ships (data/nordland-64x32): their shapes, and the
// patch-normalised descriptors derived from their pixels, which must be bit for bit the
// *_patchnorm.npy the frames were published with: by the SHA-256 its README states, and, where
// ../shared/data/nordland-64x32 lies beside the checkout, against those files themselves.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/data/dataset.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/model/image_descriptors.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace nordland_frames_test {

namespace fs = std::filesystem;

const std::string kFrames = SEQMATCHNET_SOURCE_DIR "/data/nordland-64x32/";

std::string sha256_of(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return sha256_hex(std::string_view(static_cast<const char*>(c.data_ptr()), static_cast<size_t>(c.nbytes())));
}

struct Season {
  const char* name;
  const char* pixels_sha256;
  const char* patchnorm_sha256;
};
const Season kSeasons[] = {
    {"summer", "55896e7f7f7b2969577ccc71d9d4ae5aea4f1112a721c3fc21b69549f9036935",
     "e18f1cc75676a3ad060ad494931d67e5c4b57d951105994b1513f9be302035fc"},
    {"winter", "265d456676c51bceb688838e25997af81304fc7af1f099614ad811e55c856062",
     "ba25576c07ce792a7d536835799a68d15b4dfba8d778548afa9ba923408bc5ef"},
};

TEST(NordlandFrames, TheRepositorysFramesAreWhatTheirReadmeSays) {
  const std::string readme = test::read_file(kFrames + "README.md");
  for (const Season& s : kSeasons) {
    SCOPED_TRACE(s.name);
    const torch::Tensor pixels = read_pixel_tensor(kFrames + s.name + "_pixels.npy");
    EXPECT_EQ(pixels.sizes(), (std::vector<int64_t>{1800, 32, 64, 1}));
    EXPECT_EQ(sha256_of(pixels), s.pixels_sha256);
    EXPECT_NE(readme.find(s.pixels_sha256), std::string::npos);
    EXPECT_NE(readme.find(s.patchnorm_sha256), std::string::npos);
    const Matrix<double> positions = read_npy_float64(kFrames + s.name + "_positions.npy");
    ASSERT_EQ(positions.rows, 1800);
    ASSERT_EQ(positions.cols, 1);
    for (int64_t i = 0; i < 1800; ++i) ASSERT_EQ(positions(i, 0), static_cast<double>(i));
    std::ifstream names(kFrames + s.name + "_names.txt");
    int64_t lines = 0;
    for (std::string line; std::getline(names, line);) lines += line.empty() ? 0 : 1;
    EXPECT_EQ(lines, 1800);
  }
}

TEST(NordlandFrames, DescriptorsDerivedFromThePixelsAreThePublishedOnesBitForBit) {
  std::vector<torch::Tensor> derived;  // each season's, for the published files below
  for (const Season& s : kSeasons) {
    SCOPED_TRACE(s.name);
    const std::string pixels = kFrames + s.name + "_pixels.npy";
    // On load (a config's pixels without descriptors) and through `describe --pixels`.
    const torch::Tensor loaded = patchnorm_of_pixels(read_pixel_tensor(pixels), 8, pixels);
    derived.push_back(loaded);
    const torch::Tensor described = describe_pixels(pixels, DescribeOptions{}, torch::kCPU).descriptors;
    ASSERT_EQ(loaded.sizes(), (std::vector<int64_t>{1800, 2048}));
    EXPECT_EQ(sha256_of(loaded), s.patchnorm_sha256);
    EXPECT_TRUE(torch::equal(loaded, described));
  }
  const fs::path shared = fs::path(SEQMATCHNET_SOURCE_DIR) / "../shared/data/nordland-64x32";
  if (!fs::exists(shared / "summer_patchnorm.npy")) {
    GTEST_SKIP() << "checked by checksum only: the published *_patchnorm.npy are not beside the checkout (" << shared
                 << ")";
  }
  for (size_t i = 0; i < std::size(kSeasons); ++i) {
    const Season& s = kSeasons[i];
    const torch::Tensor published = read_descriptor_tensor((shared / (std::string(s.name) + "_patchnorm.npy")).string());
    EXPECT_TRUE(torch::equal(derived[i], published)) << s.name;
  }
}

}  // namespace nordland_frames_test
}  // namespace seqmatchnet
