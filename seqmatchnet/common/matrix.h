#pragma once
// A plain row-major 2-D array: what the file readers and the simulator produce, before the
// data becomes a torch::Tensor. Kept free of LibTorch so that I/O and simulation compile fast.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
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

// Read-only rows x cols values, row-major, owned by someone else (a Matrix, a tensor's memory),
// so that writers can take a 256 MB distance matrix straight from the tensor that holds it
// instead of from a copy. A Matrix converts to its view implicitly.
template <typename T>
struct MatrixView {
  int64_t rows = 0;
  int64_t cols = 0;
  const T* values = nullptr;  // rows * cols; element (r, c) is values[r * cols + c]

  MatrixView(int64_t r, int64_t c, const T* v) : rows(r), cols(c), values(v) {}
  MatrixView(const Matrix<T>& m) : rows(m.rows), cols(m.cols), values(m.values.data()) {  // NOLINT: implicit
    if (static_cast<int64_t>(m.values.size()) != m.rows * m.cols) {
      throw std::logic_error("matrix holds " + std::to_string(m.values.size()) + " values for [" +
                             std::to_string(m.rows) + ", " + std::to_string(m.cols) + "]");
    }
  }
  int64_t size() const { return rows * cols; }
};

}  // namespace seqmatchnet
