#pragma once
// What is computed from one decoded image before any network sees it: the built-in
// patch-normalised descriptor (SeqSLAM's), or the input tensor of an image model. Both run in
// the decoding threads (frame_pipeline.h), so the model's thread does nothing but the model.

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace seqmatchnet {

// The classic SeqSLAM descriptor, exactly as the Nordland frames' published *_patchnorm.npy:
// grey (OpenCV's BGR -> grey for colour), on the 0..255 scale (16-bit images divided by 257),
// resized to width x height (area interpolation) unless it already has that size, split into
// patch x patch patches in row-major patch order, each patch's pixels (row-major inside it)
// mapped to (x - mean) / (std + 0.001) with the population std, and the whole vector L2
// normalised (an image without any contrast gives zeros). width * height values. Computed in
// float32 with NumPy's order of summation, so that the descriptors are the published ones bit
// for bit, not only to rounding.
struct PatchNormGeometry {
  int width = 64;
  int height = 32;
  int patch = 8;
};
std::vector<float> patchnorm_descriptor(const cv::Mat& image, const PatchNormGeometry& geometry);

// An image model's input: RGB (grey images repeated on three channels), scaled to [0, 1] (8-bit
// by 1/255, 16-bit by 1/65535), resized to width x height when both are > 0 (area interpolation
// when shrinking, bilinear when enlarging), each channel normalised to (x - mean) / std, laid out
// [3, H, W] (channel-major, as torchvision's).
struct ModelInputOptions {
  int width = 0;   // 0: the image's own size
  int height = 0;
  std::array<float, 3> mean = {0.485f, 0.456f, 0.406f};  // ImageNet's
  std::array<float, 3> std = {0.229f, 0.224f, 0.225f};
};
std::vector<float> model_input(const cv::Mat& image, const ModelInputOptions& options);

// The image as 8-bit pixels, for image models trained from frames (Traversal::pixels): grey
// (channels 1; OpenCV's BGR -> grey) or RGB (channels 3; grey repeated), resized to width x height
// when both are > 0 (area interpolation when shrinking, bilinear when enlarging) after the
// channel conversion, 16-bit images divided by 257, rounded to 0..255; laid out [H, W, C] as
// floats (the frame pipeline's rows), each an integer.
std::vector<float> thumbnail_pixels(const cv::Mat& image, int width, int height, int channels);

}  // namespace seqmatchnet
