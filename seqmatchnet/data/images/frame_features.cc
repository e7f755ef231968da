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

// NumPy's pairwise sum of float32 values (np.sum of a contiguous float32 array, from 0): eight
// running sums over blocks of up to 128, the halves of a longer run summed apart. The published
// Nordland descriptors were computed so, in float32 throughout; a sum in double, or in another
// order, differs from them in the last bit of a value in about one frame in four.
float pairwise_sum(const float* a, size_t n) {
  if (n < 8) {
    float sum = 0;
    for (size_t i = 0; i < n; ++i) sum += a[i];
    return sum;
  }
  if (n <= 128) {
    float r[8];
    for (size_t j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - n % 8; i += 8) {
      for (size_t j = 0; j < 8; ++j) r[j] += a[i + j];
    }
    float sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) sum += a[i];
    return sum;
  }
  size_t half = n / 2;
  half -= half % 8;
  return pairwise_sum(a, half) + pairwise_sum(a + half, n - half);
}

}  // namespace

std::vector<float> patchnorm_descriptor(const cv::Mat& image, const PatchNormGeometry& g) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const cv::Mat pixels = resized(as_float(grey, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0), g.width, g.height);
  const int p = g.patch;
  const auto n = static_cast<size_t>(p * p);
  const float count = static_cast<float>(n);
  std::vector<float> out;
  out.reserve(static_cast<size_t>(g.width) * g.height);
  std::vector<float> v(n), squares(n);
  // As NumPy computes (x - x.mean()) / (x.std() + 0.001) of a float32 patch, and v / sqrt((v * v).sum()).
  for (int py = 0; py < g.height / p; ++py) {
    for (int px = 0; px < g.width / p; ++px) {
      for (int y = 0; y < p; ++y) {
        const float* row = pixels.ptr<float>(py * p + y) + px * p;
        for (int x = 0; x < p; ++x) v[static_cast<size_t>(y * p + x)] = row[x];
      }
      const float mean = pairwise_sum(v.data(), n) / count;
      for (size_t i = 0; i < n; ++i) {
        v[i] -= mean;
        squares[i] = v[i] * v[i];
      }
      const float divisor = std::sqrt(pairwise_sum(squares.data(), n) / count) + 0.001F;
      for (float x : v) out.push_back(x / divisor);
    }
  }
  squares.resize(out.size());
  for (size_t i = 0; i < out.size(); ++i) squares[i] = out[i] * out[i];
  const float norm = std::sqrt(pairwise_sum(squares.data(), squares.size()));
  if (norm > 0) {
    for (float& x : out) x /= norm;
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
