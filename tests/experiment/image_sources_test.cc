// The descriptor cache of data.*.images keeps a model's bf16 descriptors apart from its fp32 ones
// (they differ by bf16's rounding), keys auto as what it resolves to, and for patchnorm, which
// runs no model, ignores the precision.

#include "seqmatchnet/experiment/image_sources.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "seqmatchnet/runtime/precision.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace image_sources_test {

class ImageSources : public test::TempFolderTest {
 protected:
  ImageSources() : TempFolderTest("image_sources_") {}

  void SetUp() override {
    TempFolderTest::SetUp();
    std::filesystem::create_directories(path("frames"));
    for (int i = 0; i < 3; ++i) cv::imwrite(path("frames/" + std::to_string(i) + ".png"), cv::Mat(8, 16, CV_8UC1, cv::Scalar(i)));
    write_file("model.pt", "the key hashes the model file's bytes");
  }

  std::string key(DescribeMethod method, Precision precision) {
    DescribeOptions o;
    o.method = method;
    o.model = method == DescribeMethod::kModel ? path("model.pt") : "";
    o.size = {16, 8};
    o.precision = precision;
    o.cache = path("cache");
    return image_descriptor_key(path("frames"), o, torch::kCPU);
  }
};

TEST_F(ImageSources, AModelsBf16DescriptorsAreKeptApartFromItsFp32Ones) {
  const std::string fp32 = key(DescribeMethod::kModel, Precision::kFp32);
  const std::string bf16 = key(DescribeMethod::kModel, Precision::kBf16);
  EXPECT_EQ(fp32.size(), 64u);
  EXPECT_NE(fp32, bf16);
  // auto is keyed as what it resolves to on this machine.
  const Precision resolved = resolve_precision(Precision::kAuto, torch::kCPU);
  EXPECT_EQ(key(DescribeMethod::kModel, Precision::kAuto), resolved == Precision::kBf16 ? bf16 : fp32);
  // patchnorm runs no model: one key whatever the precision.
  EXPECT_EQ(key(DescribeMethod::kPatchNorm, Precision::kBf16), key(DescribeMethod::kPatchNorm, Precision::kFp32));
}

}  // namespace image_sources_test
}  // namespace seqmatchnet
