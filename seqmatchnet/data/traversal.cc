#include "seqmatchnet/data/traversal.h"

#include <random>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"

namespace seqmatchnet {

Traversal Traversal::slice(int64_t begin, int64_t end) const {
  Traversal out;
  out.name = name + "[" + std::to_string(begin) + ":" + std::to_string(end) + "]";
  out.descriptors = descriptors.slice(0, begin, end);
  out.positions = positions.slice(0, begin, end);
  out.seq_bounds = (seq_bounds.slice(0, begin, end).clamp(begin, end) - begin).contiguous();
  if (has_pixels()) out.pixels = pixels.slice(0, begin, end);
  return out;
}

Traversal Traversal::slice(const std::vector<std::pair<int64_t, int64_t>>& ranges) const {
  if (ranges.size() <= 1) return ranges.empty() ? slice(0, 0) : slice(ranges[0].first, ranges[0].second);
  std::vector<torch::Tensor> descriptor_parts, position_parts, bound_parts, pixel_parts;
  std::string ranges_text;
  int64_t offset = 0;
  for (const auto& [begin, end] : ranges) {
    const Traversal part = slice(begin, end);
    descriptor_parts.push_back(part.descriptors);
    position_parts.push_back(part.positions);
    bound_parts.push_back(part.seq_bounds + offset);
    if (has_pixels()) pixel_parts.push_back(part.pixels);
    offset += end - begin;
    ranges_text += (ranges_text.empty() ? "" : ",") + std::to_string(begin) + ":" + std::to_string(end);
  }
  Traversal out;
  out.name = name + "[" + ranges_text + "]";
  out.descriptors = torch::cat(descriptor_parts);
  out.positions = torch::cat(position_parts);
  out.seq_bounds = torch::cat(bound_parts).contiguous();
  if (has_pixels()) out.pixels = torch::cat(pixel_parts);
  return out;
}

Traversal Traversal::drop_frames(double fraction, uint64_t seed) const {
  if (fraction <= 0) return *this;
  std::mt19937_64 rng(seed);
  const torch::Tensor bounds = seq_bounds.to(torch::kCPU, torch::kInt64).contiguous();
  const int64_t* b = bounds.data_ptr<int64_t>();
  std::vector<int64_t> kept, kept_bounds;
  for (int64_t i = 0; i < size(); ++i) {
    // 53 random bits as a uniform double in [0, 1): the same draws on every platform.
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    if (u >= fraction) kept.push_back(i);
  }
  // A kept frame's new sequence: the kept frames whose old sequence start is its own.
  const auto n = static_cast<int64_t>(kept.size());
  for (int64_t k = 0, first = 0; k < n; ++k) {
    if (k > 0 && b[2 * kept[k]] != b[2 * kept[k - 1]]) first = k;
    kept_bounds.push_back(first);
    kept_bounds.push_back(-1);  // end, filled below
  }
  for (int64_t k = n - 1, end = n; k >= 0; --k) {
    if (k < n - 1 && b[2 * kept[k]] != b[2 * kept[k + 1]]) end = k + 1;
    kept_bounds[2 * k + 1] = end;
  }
  const torch::Tensor index = torch::tensor(kept, torch::kInt64);
  Traversal out;
  out.name = name + " (" + std::to_string(size() - n) + " of " + std::to_string(size()) + " frames dropped)";
  out.descriptors = descriptors.index_select(0, index.to(descriptors.device()));
  out.positions = positions.index_select(0, index.to(positions.device()));
  out.seq_bounds = torch::tensor(kept_bounds, torch::kInt64).view({n, 2});
  if (has_pixels()) out.pixels = pixels.index_select(0, index.to(pixels.device()));
  return out;
}

namespace {

template <typename T>
torch::Tensor tensor_from(const Matrix<T>& m, torch::ScalarType type) {
  return torch::from_blob(const_cast<T*>(m.values.data()), {m.rows, m.cols}, type).clone();
}

template <typename T>
Matrix<T> matrix_from(const torch::Tensor& t, torch::ScalarType type) {
  const torch::Tensor c = t.to(torch::kCPU, type).contiguous().reshape({t.size(0), -1});
  Matrix<T> m(c.size(0), c.size(1));
  std::copy(c.data_ptr<T>(), c.data_ptr<T>() + c.numel(), m.values.begin());
  return m;
}

}  // namespace

Traversal make_traversal(const std::string& name, const Matrix<float>& descriptors,
                         const Matrix<double>& positions, const Matrix<int64_t>& seq_bounds) {
  return make_traversal(name, tensor_from(descriptors, torch::kFloat32), positions, seq_bounds);
}

Traversal make_traversal(const std::string& name, torch::Tensor descriptors, const Matrix<double>& positions,
                         const Matrix<int64_t>& seq_bounds) {
  const int64_t frames = descriptors.size(0);
  if (positions.rows != frames) {
    throw UserError(name + ": positions have " + std::to_string(positions.rows) + " rows, descriptors " +
                    std::to_string(frames) + " (expected one position per frame)");
  }
  Traversal t;
  t.name = name;
  t.descriptors = std::move(descriptors);
  t.positions = tensor_from(positions, torch::kFloat64);
  if (seq_bounds.empty()) {
    t.seq_bounds = single_sequence_bounds(frames);
    return t;
  }
  if (seq_bounds.rows != frames || seq_bounds.cols != 2) {
    throw UserError(name + ": sequence bounds are [" + std::to_string(seq_bounds.rows) + ", " +
                    std::to_string(seq_bounds.cols) + "], expected [" + std::to_string(frames) +
                    ", 2] (one [start, end) per frame)");
  }
  for (int64_t i = 0; i < seq_bounds.rows; ++i) {
    const int64_t start = seq_bounds(i, 0), end = seq_bounds(i, 1);
    if (!(start <= i && i < end && end <= frames)) {
      throw UserError(name + ": sequence bound of frame " + std::to_string(i) + " is [" + std::to_string(start) +
                      ", " + std::to_string(end) + "), expected start <= " + std::to_string(i) + " < end <= " +
                      std::to_string(frames));
    }
  }
  t.seq_bounds = tensor_from(seq_bounds, torch::kInt64);
  return t;
}

Matrix<float> to_float_matrix(const torch::Tensor& t) { return matrix_from<float>(t, torch::kFloat32); }
Matrix<double> to_double_matrix(const torch::Tensor& t) { return matrix_from<double>(t, torch::kFloat64); }
Matrix<int64_t> to_int64_matrix(const torch::Tensor& t) { return matrix_from<int64_t>(t, torch::kInt64); }

}  // namespace seqmatchnet
