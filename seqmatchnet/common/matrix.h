#pragma once
// A plain row-major 2-D array: what the file readers and the simulator produce, before the
// data becomes a torch::Tensor. Kept free of LibTorch so that I/O and simulation compile fast.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace seqmatchnet {

template <typename T>
struct Matrix {
  int64_t rows = 0;
  int64_t cols = 0;
  std::vector<T> values;  // rows * cols, row-major: element (r, c) is values[r * cols + c]

  Matrix() = default;
  Matrix(int64_t r, int64_t c, T fill = T{}) : rows(r), cols(c), values(static_cast<size_t>(r * c), fill) {}

  T& operator()(int64_t r, int64_t c) { return values[static_cast<size_t>(r * cols + c)]; }
  const T& operator()(int64_t r, int64_t c) const { return values[static_cast<size_t>(r * cols + c)]; }
  T* row(int64_t r) { return values.data() + r * cols; }
  const T* row(int64_t r) const { return values.data() + r * cols; }
  bool empty() const { return rows == 0 || cols == 0; }
};

}  // namespace seqmatchnet
