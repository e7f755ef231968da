// Images in: natural file-name order, folders, lists and videos as frame sources, decoding of
// grey / colour / 16-bit images, the patch-normalised descriptor (the Nordland pixels written as
// PNG files describe as the pixels do, and as the published descriptors where they lie beside
// the checkout), the model input layout, and the decoding pipeline's order and errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "seqmatchnet/data/images/describe_options.h"
#include "seqmatchnet/data/images/frame_features.h"
#include "seqmatchnet/data/images/frame_pipeline.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/data/images/natural_order.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

const fs::path kNordland = fs::path(SEQMATCHNET_SOURCE_DIR) / "data" / "nordland-64x32";
// The descriptors the frames were published with, where a developer has them beside the checkout.
const fs::path kPublished = fs::path(SEQMATCHNET_SOURCE_DIR) / ".." / "shared" / "data" / "nordland-64x32";

// The pixels of a uint8 .npy array [N, H, W] (NumPy format 1.0 / 2.0), for the Nordland frames.
std::vector<uint8_t> read_uint8_npy(const fs::path& path, std::vector<int64_t>* shape) {
  std::ifstream in(path, std::ios::binary);
  std::string magic(8, '\0');
  in.read(magic.data(), 8);
  uint32_t header_size = 0;
  if (magic[6] == 1) {
    uint16_t n = 0;
    in.read(reinterpret_cast<char*>(&n), 2);
    header_size = n;
  } else {
    in.read(reinterpret_cast<char*>(&header_size), 4);
  }
  std::string header(header_size, '\0');
  in.read(header.data(), header_size);
  EXPECT_NE(header.find("|u1"), std::string::npos) << header;
  const size_t open = header.find('(', header.find("shape")), close = header.find(')', open);
  std::string dims = header.substr(open + 1, close - open - 1);
  shape->clear();
  for (size_t at = 0; at < dims.size();) {
    const size_t comma = dims.find(',', at);
    const std::string d = dims.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (d.find_first_not_of(' ') != std::string::npos) shape->push_back(std::stoll(d));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  int64_t total = 1;
  for (int64_t d : *shape) total *= d;
  std::vector<uint8_t> values(static_cast<size_t>(total));
  in.read(reinterpret_cast<char*>(values.data()), total);
  return values;
}

class Images : public test::TempFolderTest {
 protected:
  Images() : TempFolderTest("images_") {}

  std::string write_png(const std::string& name, const cv::Mat& image) {
    const std::string p = path(name);
    fs::create_directories(fs::path(p).parent_path());
    EXPECT_TRUE(cv::imwrite(p, image)) << p;
    return p;
  }
};

TEST(NaturalOrder, NumbersCompareAsNumbers) {
  std::vector<std::string> names = {"frame10.png", "frame2.png", "frame1.png", "a.png", "frame02.png", "frame1b.png",
                                    "frame100.png", "Frame3.png"};
  std::sort(names.begin(), names.end(), natural_less);
  EXPECT_EQ(names, (std::vector<std::string>{"Frame3.png", "a.png", "frame1.png", "frame1b.png", "frame2.png",
                                             "frame02.png", "frame10.png", "frame100.png"}));
  EXPECT_FALSE(natural_less("x", "x"));
  EXPECT_TRUE(natural_less("img_9_1", "img_10_0"));
  EXPECT_TRUE(natural_less("seq", "seq1"));
}

TEST_F(Images, AFolderIsItsImagesInNaturalOrderAndEveryNthKeepsTheFirst) {
  const cv::Mat grey(4, 8, CV_8UC1, cv::Scalar(7));
  for (int i : {10, 2, 1, 33, 3}) write_png("drive/frame" + std::to_string(i) + ".png", grey);
  write_file("drive/notes.txt", "not an image");
  const ImageSource s = open_image_source(path("drive"));
  EXPECT_EQ(s.kind, ImageSourceKind::kFolder);
  std::vector<std::string> names;
  for (const FrameRef& f : s.frames) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"frame1.png", "frame2.png", "frame3.png", "frame10.png", "frame33.png"}));
  const ImageSource every2 = open_image_source(path("drive"), 2);
  ASSERT_EQ(every2.frames.size(), 3u);
  EXPECT_EQ(every2.frames[1].name, "frame3.png");
  EXPECT_EQ(every2.frames[2].file, path("drive/frame33.png"));
}

TEST_F(Images, AListIsItsOrderWithPathsRelativeToTheList) {
  const cv::Mat grey(4, 8, CV_8UC1, cv::Scalar(7));
  write_png("imgs/b.png", grey);
  write_png("imgs/a.png", grey);
  const std::string list = write_file("list.txt", "# drive 1\nimgs/b.png\n\n  imgs/a.png  \n" + path("imgs/b.png") + "\n");
  const ImageSource s = open_image_source(list);
  EXPECT_EQ(s.kind, ImageSourceKind::kList);
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(s.frames[0].file, path("imgs/b.png"));
  EXPECT_EQ(s.frames[1].name, "imgs/a.png");
  EXPECT_EQ(s.frames[2].file, path("imgs/b.png"));
}

TEST_F(Images, BadSourcesNameThePathAndWhatWasExpected) {
  fs::create_directories(path("empty"));
  write_file("empty/readme.md", "x");
  EXPECT_EQ(test::error_of([&] { open_image_source(path("empty")); }),
            path("empty") + ": no image files in the folder (expected .png, .jpg, .bmp, .tif, ...)");
  EXPECT_EQ(test::error_of([&] { open_image_source(path("nowhere")); }),
            path("nowhere") + ": not found (expected a folder of images, a .txt list of image paths, or a video file)");
  const std::string list = write_file("list.txt", "a.png\n");
  EXPECT_EQ(test::error_of([&] { open_image_source(list); }), list + ": line 1: " + path("a.png") + ": no such image file");
  const std::string blank = write_file("blank.txt", "# nothing\n\n");
  EXPECT_EQ(test::error_of([&] { open_image_source(blank); }),
            blank + ": the image list names no image (one path per line expected)");
  const std::string fake = write_file("clip.mp4", "this is not a video");
  EXPECT_TRUE(test::error_of([&] { VideoFrames v(fake); }).rfind(fake + ": cannot open the video", 0) == 0);
}

TEST_F(Images, DecodesGreyColour16BitAndDropsAlphaButNamesATruncatedFile) {
  cv::Mat colour(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_EQ(decode_image(write_png("c.png", colour)).type(), CV_8UC3);
  cv::Mat deep(2, 3, CV_16UC1, cv::Scalar(60000));
  const cv::Mat read_deep = decode_image(write_png("d.png", deep));
  EXPECT_EQ(read_deep.type(), CV_16UC1);
  EXPECT_EQ(read_deep.at<uint16_t>(1, 2), 60000);
  cv::Mat alpha(2, 3, CV_8UC4, cv::Scalar(1, 2, 3, 255));
  const cv::Mat no_alpha = decode_image(write_png("a.png", alpha));
  EXPECT_EQ(no_alpha.type(), CV_8UC3);
  EXPECT_EQ(no_alpha.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  const std::string whole = test::read_file(write_png("t.png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(5))));
  const std::string cut = write_file("cut.png", whole.substr(0, whole.size() / 2));
  EXPECT_EQ(test::error_of([&] { decode_image(cut); }), cut + ": cannot decode: truncated (the file ends early)");
  // Bytes after the end of the image (a motion photo's video, a maker's trailer) are fine; an
  // EXIF-sized marker early in a cut JPEG does not make it whole.
  std::vector<uchar> jpeg;
  cv::Mat noisy(48, 64, CV_8UC3);
  cv::randu(noisy, 0, 255);
  ASSERT_TRUE(cv::imencode(".jpg", noisy, jpeg));
  const std::string jpeg_bytes(jpeg.begin(), jpeg.end());
  // A JPEG whose end-of-image marker is its last two bytes, as every encoder writes one.
  EXPECT_EQ(decode_image(write_file("plain.jpg", jpeg_bytes)).cols, 64);
  EXPECT_EQ(decode_image(write_file("motion.jpg", jpeg_bytes + std::string(5000, '\x42') + "\xff\xd8ftypmp42")).cols, 64);
  EXPECT_EQ(decode_image(write_file("trailer.png", whole + "trailer bytes")).cols, 64);
  const std::string cut_jpeg = write_file("cut.jpg", jpeg_bytes.substr(0, jpeg_bytes.size() * 2 / 3));
  EXPECT_EQ(test::error_of([&] { decode_image(cut_jpeg); }), cut_jpeg + ": cannot decode: truncated (the file ends early)");
  const std::string junk = write_file("junk.bmp", "BM not really a bitmap");
  EXPECT_EQ(test::error_of([&] { decode_image(junk); }), junk + ": cannot decode: not an image OpenCV reads, or truncated");
  EXPECT_EQ(test::error_of([&] { decode_image(path("gone.png")); }), path("gone.png") + ": no such image file");
}

TEST_F(Images, PatchNormOfAHandMadeImageIsThePatchwiseStandardisedVector) {
  // 2 x 4 pixels, patches of 2: two patches, [0 1; 4 5] and [2 3; 6 7].
  cv::Mat image(2, 4, CV_8UC1);
  for (int i = 0; i < 8; ++i) image.at<uint8_t>(i / 4, i % 4) = static_cast<uint8_t>(i);
  const std::vector<float> d = patchnorm_descriptor(image, {4, 2, 2});
  const double std = std::sqrt(((1.5 * 1.5) * 2 + (2.5 * 2.5) * 2) / 4.0);  // population std of {0, 1, 4, 5}
  std::vector<double> expected;
  for (double v : {0.0, 1.0, 4.0, 5.0, 2.0, 3.0, 6.0, 7.0}) {
    const double mean = v == 0 || v == 1 || v == 4 || v == 5 ? 2.5 : 4.5;
    expected.push_back((v - mean) / (std + 0.001));
  }
  double norm = 0;
  for (double e : expected) norm += e * e;
  ASSERT_EQ(d.size(), 8u);
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(d[i], expected[i] / std::sqrt(norm), 1e-6) << i;
  // A flat image has no contrast: zeros, not NaN.
  for (float v : patchnorm_descriptor(cv::Mat(2, 4, CV_8UC1, cv::Scalar(9)), {4, 2, 2})) EXPECT_EQ(v, 0.0f);
}

// The Nordland frames written as PNG files, as a user's camera log holds them, describe as the
// pixels themselves do (the descriptors the frames were published with, bit for bit:
// tests/data/nordland_frames_test.cc), and within 1e-5 of the published files where they lie
// beside the checkout.
TEST_F(Images, PatchNormOfNordlandPixelsWrittenAsPngEqualsThePixelsOwn) {
  std::vector<int64_t> shape;
  const std::vector<uint8_t> pixels = read_uint8_npy(kNordland / "summer_pixels.npy", &shape);
  ASSERT_EQ(shape, (std::vector<int64_t>{1800, 32, 64}));
  const bool published = fs::exists(kPublished / "summer_patchnorm.npy");
  const Matrix<float> shared = published ? read_descriptor_matrix((kPublished / "summer_patchnorm.npy").string())
                                         : Matrix<float>();
  const int64_t frames = 300;  // every 6th of the 1800, across the whole stretch
  for (int64_t k = 0; k < frames; ++k) {
    const int64_t i = k * 6;
    cv::Mat image(32, 64, CV_8UC1, const_cast<uint8_t*>(pixels.data() + i * 32 * 64));
    write_png("nordland/" + std::to_string(i) + ".png", image);
  }
  const ImageSource source = open_image_source(path("nordland"));
  ASSERT_EQ(static_cast<int64_t>(source.frames.size()), frames);
  FramePipelineOptions o;
  o.batch = 7;
  o.threads = 2;
  FramePipeline pipeline(source, o, [](const cv::Mat& im) { return patchnorm_descriptor(im, {64, 32, 8}); });
  FrameBatch batch;
  double worst = 0;
  int64_t row = 0;
  while (pipeline.next(batch)) {
    ASSERT_EQ(batch.row_size, 2048);
    for (size_t f = 0; f < batch.frames.size(); ++f, ++row) {
      const int64_t i = std::stoll(batch.frames[f].name);
      ASSERT_EQ(i, row * 6) << "natural order of 0.png, 6.png, 12.png, ...";
      const cv::Mat frame(32, 64, CV_8UC1, const_cast<uint8_t*>(pixels.data() + i * 32 * 64));
      const std::vector<float> own = patchnorm_descriptor(frame, {64, 32, 8});
      for (int64_t c = 0; c < 2048; ++c) {
        ASSERT_EQ(batch.values[f * 2048 + c], own[static_cast<size_t>(c)]) << "frame " << i << ", value " << c;
        if (published) worst = std::max(worst, std::abs(static_cast<double>(batch.values[f * 2048 + c]) - shared(i, c)));
      }
    }
  }
  EXPECT_EQ(row, frames);
  EXPECT_LE(worst, 1e-5);
  if (!published) GTEST_SKIP() << "compared with the pixels' own only: " << kPublished.string() << " is absent";
}

TEST_F(Images, ModelInputIsRgbInZeroOneNormalisedChannelMajor) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 0, 51);  // B G R
  bgr.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 255, 102);
  ModelInputOptions o;
  o.mean = {0.5f, 0.25f, 0.0f};
  o.std = {0.5f, 0.25f, 2.0f};
  const std::vector<float> x = model_input(bgr, o);
  ASSERT_EQ(x.size(), 6u);
  // R plane, G plane, B plane; pixel 0 then 1.
  EXPECT_NEAR(x[0], (0.2f - 0.5f) / 0.5f, 1e-6);
  EXPECT_NEAR(x[1], (0.4f - 0.5f) / 0.5f, 1e-6);
  EXPECT_NEAR(x[2], (0.0f - 0.25f) / 0.25f, 1e-6);
  EXPECT_NEAR(x[3], (1.0f - 0.25f) / 0.25f, 1e-6);
  EXPECT_NEAR(x[4], 1.0f / 2.0f, 1e-6);
  EXPECT_NEAR(x[5], 0.0f, 1e-6);
  o.width = 4;
  o.height = 2;
  EXPECT_EQ(model_input(bgr, o).size(), 3u * 4 * 2);  // resized when a size is given
}

TEST_F(Images, AVideoGivesItsFramesInOrderWithNumbersAndTimestamps) {
  const std::string video = path("clip.avi");
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 32), false);
    ASSERT_TRUE(writer.isOpened()) << "OpenCV's FFmpeg backend cannot write MJPG here";
    for (int i = 0; i < 12; ++i) writer.write(cv::Mat(32, 64, CV_8UC1, cv::Scalar(i * 20)));
  }
  VideoFrames all(video);
  DecodedFrame frame;
  std::vector<int64_t> numbers;
  while (all.next(frame)) {
    const int64_t n = static_cast<int64_t>(numbers.size());
    EXPECT_EQ(frame.ref.video_frame, n);
    EXPECT_NEAR(frame.ref.seconds, 0.1 * n, 1e-6) << n;
    EXPECT_NEAR(cv::mean(frame.image)[0], n * 20.0, 3.0) << "frame " << n << " decoded out of order";
    EXPECT_EQ(frame.ref.name, video + "#" + std::to_string(n));
    numbers.push_back(n);
  }
  EXPECT_EQ(numbers.size(), 12u);
  VideoFrames thirds(video, 3);
  numbers.clear();
  while (thirds.next(frame)) numbers.push_back(frame.ref.video_frame);
  EXPECT_EQ(numbers, (std::vector<int64_t>{0, 3, 6, 9}));

  // Through the pipeline: batches across the video's end, rows in order.
  const ImageSource source = open_image_source(video, 1);
  FramePipelineOptions o;
  o.batch = 5;
  FramePipeline pipeline(source, o, [](const cv::Mat& im) { return std::vector<float>{static_cast<float>(cv::mean(im)[0])}; });
  FrameBatch batch;
  std::vector<float> means;
  while (pipeline.next(batch)) means.insert(means.end(), batch.values.begin(), batch.values.end());
  ASSERT_EQ(means.size(), 12u);
  for (size_t i = 0; i < 12; ++i) EXPECT_NEAR(means[i], 20.0 * i, 3.0) << i;
}

TEST_F(Images, ThePipelineGivesBatchesInOrderAndNamesTheImageThatBreaksIt) {
  for (int i = 0; i < 40; ++i) write_png("f/" + std::to_string(i) + ".png", cv::Mat(3, 5, CV_8UC1, cv::Scalar(i)));
  FramePipelineOptions o;
  o.batch = 3;
  o.threads = 4;
  o.queue_batches = 2;
  FramePipeline pipeline(open_image_source(path("f")), o,
                         [](const cv::Mat& im) { return std::vector<float>{static_cast<float>(im.at<uint8_t>(0, 0))}; });
  FrameBatch batch;
  std::vector<float> seen;
  int64_t expected_first = 0;
  while (pipeline.next(batch)) {
    EXPECT_EQ(batch.first, expected_first);
    expected_first += static_cast<int64_t>(batch.frames.size());
    seen.insert(seen.end(), batch.values.begin(), batch.values.end());
  }
  ASSERT_EQ(seen.size(), 40u);
  for (size_t i = 0; i < 40; ++i) EXPECT_EQ(seen[i], static_cast<float>(i));

  write_png("f/17.png", cv::Mat(4, 5, CV_8UC1, cv::Scalar(1)));  // another size
  o.same_size = true;
  FramePipeline sized(open_image_source(path("f")), o, [](const cv::Mat& im) { return std::vector<float>(im.total()); });
  EXPECT_EQ(test::error_of([&] {
              while (sized.next(batch)) {
              }
            }),
            "17.png: 5x4 pixels, expected 5x3 like 15.png (give a size to resize every image)");
  const std::string cut = path("f/20.png");
  const std::string whole = test::read_file(cut);
  write_file("f/20.png", whole.substr(0, 20));
  FramePipeline broken(open_image_source(path("f")), FramePipelineOptions{},
                       [](const cv::Mat& im) { return std::vector<float>(im.total()); });
  EXPECT_EQ(test::error_of([&] {
              while (broken.next(batch)) {
              }
            }),
            cut + ": cannot decode: truncated (the file ends early)");
}

TEST(DescribeOptions, ChecksNameTheKey) {
  DescribeOptions o;
  o.check("data.describe");
  o.patch = 7;
  EXPECT_EQ(test::error_of([&] { o.check("data.describe"); }),
            "data.describe.patch: expected a patch side that divides the size 64x32, got 7");
  o = DescribeOptions{};
  o.method = DescribeMethod::kModel;
  EXPECT_EQ(test::error_of([&] { o.check("data.describe"); }),
            "data.describe.model: expected a TorchScript image model file (.pt) for method: model");
  EXPECT_EQ(parse_image_size("640x480", "--size"), (std::vector<int64_t>{640, 480}));
  EXPECT_EQ(test::error_of([&] { parse_image_size("640", "--size"); }),
            "--size: expected WIDTHxHEIGHT in pixels, e.g. 64x32, found '640'");
  EXPECT_EQ(test::error_of([&] { parse_image_size("0x4", "--size"); }),
            "--size: expected WIDTHxHEIGHT in pixels, e.g. 64x32, found '0x4'");
}

}  // namespace
}  // namespace seqmatchnet
