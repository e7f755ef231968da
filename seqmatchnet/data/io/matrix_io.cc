#include "seqmatchnet/data/io/matrix_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/hdf5_file.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/io/text_matrix.h"

namespace seqmatchnet {
namespace {

const char kReadableForms[] =
    "expected a .npy file, a .csv/.txt table, or an HDF5 dataset (file.h5 or file.h5:/group/name; "
    "also .hdf5, .he5)";
const char kWritableForms[] =
    "expected a .npy file or an HDF5 dataset (file.h5 or file.h5:/group/name; also .hdf5, .he5)";

[[noreturn]] void fail(const std::string& spec, const std::string& what) {
  throw UserError(spec + ": " + what);
}

enum class Format { kNpy, kText, kHdf5, kUnknown };

struct Source {
  Format format = Format::kUnknown;
  Hdf5Spec hdf5;
};

bool ends_with_lower(const std::string& text, const std::string& ext) {
  if (text.size() < ext.size()) return false;
  return std::equal(ext.begin(), ext.end(), text.end() - static_cast<std::ptrdiff_t>(ext.size()),
                    [](char e, char t) { return e == std::tolower(static_cast<unsigned char>(t)); });
}

// HDF5 first: in "run.h5:/x.npy" the part after the colon is a dataset name, whatever it ends in.
Source classify(const std::string& spec) {
  Source source;
  if (const auto hdf5 = parse_hdf5_spec(spec)) {
    source.format = Format::kHdf5;
    source.hdf5 = *hdf5;
  } else if (ends_with_lower(spec, ".npy")) {
    source.format = Format::kNpy;
  } else if (ends_with_lower(spec, ".csv") || ends_with_lower(spec, ".txt")) {
    source.format = Format::kText;
  }
  return source;
}

// The readers below name the file (and dataset) they were given, which is the spec; this keeps
// the promise that every message shows the spec even if a lower layer words it differently.
template <typename F>
auto naming_spec(const std::string& spec, F read) -> decltype(read()) {
  try {
    return read();
  } catch (const UserError& e) {
    if (std::string(e.what()).find(spec) != std::string::npos) throw;
    fail(spec, e.what());
  }
}

std::string shape_text(int rank, int64_t rows, int64_t cols) {
  if (rank == 1) return "1-D [" + std::to_string(rows) + "]";
  return "[" + std::to_string(rows) + ", " + std::to_string(cols) + "]";
}

template <typename T>
void require_finite(const std::string& spec, const Matrix<T>& m, const char* what) {
  for (int64_t r = 0; r < m.rows; ++r) {
    const T* row = m.row(r);
    if (!std::all_of(row, row + m.cols, [](T v) { return std::isfinite(v); })) {
      fail(spec, "row " + std::to_string(r) + " contains NaN or Inf (" + what + " must be finite)");
    }
  }
}

// One pass over the descriptors: the first row holding NaN or Inf is an error; all-zero rows
// (-0.0 included) are counted. On the bits, without early exit, so that the compiler vectorises
// it: at 8000 x 4096 this is tens of milliseconds, not the ~0.1 s of a std::isfinite loop.
int64_t check_descriptor_rows(const std::string& spec, const float* values, int64_t rows, int64_t cols) {
  constexpr uint32_t kExponent = 0x7f800000u, kMagnitude = 0x7fffffffu;
  int64_t zero_rows = 0;
  for (int64_t r = 0; r < rows; ++r) {
    const float* row = values + r * cols;
    uint32_t non_finite = 0, non_zero = 0;
    for (int64_t c = 0; c < cols; ++c) {
      uint32_t bits;
      std::memcpy(&bits, row + c, sizeof bits);
      non_finite |= static_cast<uint32_t>((bits & kExponent) == kExponent);
      non_zero |= bits & kMagnitude;
    }
    if (non_finite) fail(spec, "row " + std::to_string(r) + " contains NaN or Inf (descriptors must be finite)");
    if (non_zero == 0) ++zero_rows;
  }
  return zero_rows;
}

Matrix<float> read_float32(const std::string& spec, int* rank) {
  const Source source = classify(spec);
  switch (source.format) {
    case Format::kNpy: return read_npy_float32(spec, rank);
    case Format::kHdf5: return read_hdf5_float32(source.hdf5, rank);
    case Format::kText: fail(spec, "descriptors must be a .npy file or an HDF5 dataset, not a text table");
    case Format::kUnknown: break;
  }
  fail(spec, "unsupported file type for descriptors; expected a .npy file or an HDF5 dataset "
             "(file.h5 or file.h5:/group/name; also .hdf5, .he5)");
}

Matrix<double> read_float64(const std::string& spec, int* rank) {
  const Source source = classify(spec);
  switch (source.format) {
    case Format::kNpy: return read_npy_float64(spec, rank);
    case Format::kHdf5: return read_hdf5_float64(source.hdf5, rank);
    case Format::kText: *rank = 2; return read_text_matrix(spec);
    case Format::kUnknown: break;
  }
  fail(spec, std::string("unsupported file type; ") + kReadableForms);
}

// Text tables hold doubles; bounds must still be whole numbers.
Matrix<int64_t> integral_rows(const std::string& spec, const Matrix<double>& real) {
  Matrix<int64_t> m(real.rows, real.cols);
  for (size_t i = 0; i < real.values.size(); ++i) {
    const double v = real.values[i];
    if (v != std::trunc(v) || std::fabs(v) >= 9223372036854775808.0) {
      const auto r = static_cast<int64_t>(i) / real.cols;
      const auto c = static_cast<int64_t>(i) % real.cols;
      std::ostringstream text;
      text.precision(10);
      text << "element (" << r << ", " << c << ") is " << v << ", expected an integer";
      fail(spec, text.str());
    }
    m.values[i] = static_cast<int64_t>(v);
  }
  return m;
}

Matrix<int64_t> read_int64(const std::string& spec, int* rank) {
  const Source source = classify(spec);
  switch (source.format) {
    case Format::kNpy: return read_npy_int64(spec, rank);
    case Format::kHdf5: return read_hdf5_int64(source.hdf5, rank);
    case Format::kText: *rank = 2; return integral_rows(spec, read_text_matrix(spec));
    case Format::kUnknown: break;
  }
  fail(spec, std::string("unsupported file type; ") + kReadableForms);
}

template <typename T>
void write_any(const std::string& spec, MatrixView<T> m) {
  const Source source = classify(spec);
  if (source.format == Format::kNpy) return write_npy(spec, m);
  if (source.format == Format::kHdf5) return write_hdf5(source.hdf5, m);
  fail(spec, std::string("cannot write this file type; ") + kWritableForms);
}

}  // namespace

void read_descriptor_matrix_into(const std::string& spec, const Destination<float>& destination,
                                 DescriptorStats* stats) {
  naming_spec(spec, [&] {
    int rank = 0;
    int64_t rows = 0, cols = 0;
    float* values = nullptr;
    // The shape is refused before any memory is asked for or any data read.
    const auto checked = [&](int64_t r, int64_t c) {
      if (rank != 2) fail(spec, "expected a 2-D [N, D] array, found " + shape_text(rank, r, c));
      if (r < 1 || c < 1) {
        fail(spec, "expected a 2-D [N, D] array with N >= 1 and D >= 1, found " + shape_text(rank, r, c));
      }
      rows = r;
      cols = c;
      values = destination(r, c);
      return values;
    };
    const Source source = classify(spec);
    if (source.format == Format::kNpy) {
      read_npy_float32_into(spec, checked, &rank);
    } else {
      const Matrix<float> m = read_float32(spec, &rank);
      float* into = checked(m.rows, m.cols);
      std::copy(m.values.begin(), m.values.end(), into);
    }
    const int64_t zero_rows = check_descriptor_rows(spec, values, rows, cols);
    if (stats) stats->zero_rows = zero_rows;
  });
}

Matrix<float> read_descriptor_matrix(const std::string& spec, DescriptorStats* stats) {
  Matrix<float> m;
  read_descriptor_matrix_into(
      spec,
      [&m](int64_t rows, int64_t cols) {
        m = Matrix<float>(rows, cols);
        return m.values.data();
      },
      stats);
  return m;
}

Matrix<double> read_position_matrix(const std::string& spec) {
  return naming_spec(spec, [&] {
    int rank = 0;
    Matrix<double> m = read_float64(spec, &rank);
    if (m.rows < 1) fail(spec, "expected at least one position, found " + shape_text(rank, m.rows, m.cols));
    if (m.cols < 1 || m.cols > 3) {
      fail(spec, "expected [N, 1..3] positions (frame index or UTM metres), found " + shape_text(2, m.rows, m.cols));
    }
    require_finite(spec, m, "positions");
    return m;
  });
}

Matrix<int64_t> read_seq_bounds_matrix(const std::string& spec) {
  return naming_spec(spec, [&] {
    int rank = 0;
    Matrix<int64_t> m = read_int64(spec, &rank);
    if (rank != 2 || m.rows < 1 || m.cols != 2) {
      fail(spec, "expected [N, 2] sequence bounds (start, end) with N >= 1, found " + shape_text(rank, m.rows, m.cols));
    }
    for (int64_t r = 0; r < m.rows; ++r) {
      const int64_t start = m(r, 0);
      const int64_t end = m(r, 1);
      if (start < 0 || start >= end) {
        fail(spec, "row " + std::to_string(r) + ": expected 0 <= start < end, found start " + std::to_string(start) +
                       ", end " + std::to_string(end));
      }
    }
    return m;
  });
}

void write_matrix(const std::string& spec, MatrixView<float> m) { naming_spec(spec, [&] { write_any(spec, m); }); }
void write_matrix(const std::string& spec, MatrixView<double> m) { naming_spec(spec, [&] { write_any(spec, m); }); }
void write_matrix(const std::string& spec, MatrixView<int64_t> m) { naming_spec(spec, [&] { write_any(spec, m); }); }

}  // namespace seqmatchnet
