#include "seqmatchnet/data/images/frame_features.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace seqmatchnet {

namespace {

// The image as float on the 0..255 scale (grey) or 0..1 (colour for models) - see callers.
cv::Mat as_float(const cv::Mat& image, double scale) {
  cv::Mat f;
  image.convertTo(f, CV_32F, scale);
  return f;
}

cv::Mat resized(const cv::Mat& image, int width, int height) {
  if (width <= 0 || height <= 0 || (image.cols == width && image.rows == height)) return image;
  cv::Mat out;
  const bool shrinking = width < image.cols || height < image.rows;
  cv::resize(image, out, cv::Size(width, height), 0, 0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

}  // namespace

std::vector<float> patchnorm_descriptor(const cv::Mat& image, const PatchNormGeometry& g) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const cv::Mat pixels = resized(as_float(grey, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0), g.width, g.height);
  const int p = g.patch, n = p * p;
  std::vector<float> out;
  out.reserve(static_cast<size_t>(g.width) * g.height);
  std::vector<double> v(static_cast<size_t>(n));
  for (int py = 0; py < g.height / p; ++py) {
    for (int px = 0; px < g.width / p; ++px) {
      double sum = 0;
      for (int y = 0; y < p; ++y) {
        const float* row = pixels.ptr<float>(py * p + y) + px * p;
        for (int x = 0; x < p; ++x) sum += (v[static_cast<size_t>(y * p + x)] = row[x]);
      }
      const double mean = sum / n;
      double squares = 0;
      for (double x : v) squares += (x - mean) * (x - mean);
      const double scale = 1.0 / (std::sqrt(squares / n) + 0.001);
      for (double x : v) out.push_back(static_cast<float>((x - mean) * scale));
    }
  }
  double norm = 0;
  for (float x : out) norm += static_cast<double>(x) * x;
  if (norm > 0) {
    const double inv = 1.0 / std::sqrt(norm);
    for (float& x : out) x = static_cast<float>(x * inv);
  }
  return out;
}

std::vector<float> model_input(const cv::Mat& image, const ModelInputOptions& o) {
  cv::Mat rgb;
  if (image.channels() == 1) cv::cvtColor(image, rgb, cv::COLOR_GRAY2RGB);
  else cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  const cv::Mat f = resized(as_float(rgb, image.depth() == CV_16U ? 1.0 / 65535.0 : 1.0 / 255.0), o.width, o.height);
  const size_t plane = static_cast<size_t>(f.rows) * f.cols;
  std::vector<float> out(3 * plane);
  for (int y = 0; y < f.rows; ++y) {
    const cv::Vec3f* row = f.ptr<cv::Vec3f>(y);
    for (int x = 0; x < f.cols; ++x) {
      const size_t at = static_cast<size_t>(y) * f.cols + x;
      for (int c = 0; c < 3; ++c) out[c * plane + at] = (row[x][c] - o.mean[c]) / o.std[c];
    }
  }
  return out;
}

std::vector<float> thumbnail_pixels(const cv::Mat& image, int width, int height, int channels) {
  cv::Mat converted;
  if (channels == 1) {
    converted = image;
    if (image.channels() == 3) cv::cvtColor(image, converted, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 1) {
    cv::cvtColor(image, converted, cv::COLOR_GRAY2RGB);
  } else {
    cv::cvtColor(image, converted, cv::COLOR_BGR2RGB);
  }
  cv::Mat eight;
  converted.convertTo(eight, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  const cv::Mat sized = resized(eight, width, height);
  std::vector<float> out;
  out.reserve(sized.total() * static_cast<size_t>(sized.channels()));
  for (int y = 0; y < sized.rows; ++y) {
    const uint8_t* row = sized.ptr<uint8_t>(y);
    for (int x = 0; x < sized.cols * sized.channels(); ++x) out.push_back(static_cast<float>(row[x]));
  }
  return out;
}

}  // namespace seqmatchnet
