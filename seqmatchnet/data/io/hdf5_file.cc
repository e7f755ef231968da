#include "seqmatchnet/data/io/hdf5_file.h"

#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <limits>
#include <new>
#include <stdexcept>
#include <vector>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/format_text.h"

namespace seqmatchnet {
namespace {

constexpr size_t kMaxListed = 10;  // datasets named in an error message before "... and N more"

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw UserError(where + ": " + what);
}

// HDF5 prints an error stack to stderr on every failed call unless told not to; our messages
// replace it. Cheap, so every entry point calls it rather than relying on one global setup.
void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      close();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Returns false when closing failed, which for a file being written means data was lost.
  bool close() {
    const bool ok = id_ < 0 || closer_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

bool has_hdf5_extension(const std::string& file) {
  std::string lower = file;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const std::string ext : {".h5", ".hdf5", ".he5"}) {
    if (lower.size() >= ext.size() && lower.compare(lower.size() - ext.size(), ext.size(), ext) == 0) return true;
  }
  return false;
}

// ---- Finding datasets -----------------------------------------------------------------------

herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t* info, void* names) {
  if (info->type != H5L_TYPE_HARD) return 0;  // soft/external links may dangle; real datasets suffice
  const Handle object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
  if (object.valid() && H5Iget_type(object.get()) == H5I_DATASET) {
    static_cast<std::vector<std::string>*>(names)->push_back("/" + std::string(name));
  }
  return 0;
}

std::vector<std::string> list_datasets(hid_t file) {
  std::vector<std::string> names;
  H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &names);
  return names;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (size_t i = 0; i < names.size() && i < kMaxListed; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > kMaxListed) text += ", ... and " + std::to_string(names.size() - kMaxListed) + " more";
  return text;
}

std::string holdings(hid_t file) {
  const auto names = list_datasets(file);
  return names.empty() ? "the file holds no datasets" : "the file holds: " + joined(names);
}

// Errors name the spec as given ("x.h5:/desc: file not found"), so the user sees what they typed.
Handle open_file(const Hdf5Spec& spec) {
  namespace fs = std::filesystem;
  const std::string where = hdf5_spec_text(spec);
  std::error_code ec;
  const fs::file_status status = fs::status(spec.file, ec);
  if (!fs::exists(status)) fail(where, "file not found");
  if (fs::is_directory(status)) fail(where, "is a folder, expected an HDF5 file");
  const htri_t is_hdf5 = H5Fis_hdf5(spec.file.c_str());
  if (is_hdf5 == 0) fail(where, "not an HDF5 file");
  if (is_hdf5 < 0) fail(where, "cannot read the file (permission denied?)");
  Handle file(H5Fopen(spec.file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) {
    fail(where,
         "cannot open as HDF5 (damaged or truncated? on a network file system try HDF5_USE_FILE_LOCKING=FALSE)");
  }
  return file;
}

std::string resolve_dataset(hid_t file, const Hdf5Spec& spec) {
  if (!spec.dataset.empty()) return spec.dataset;
  const auto names = list_datasets(file);
  if (names.size() == 1) return names.front();
  if (names.empty()) fail(spec.file, "holds no datasets");
  fail(spec.file, "holds " + std::to_string(names.size()) + " datasets (" + joined(names) + "); name one, e.g. " +
                      spec.file + ":" + names.front());
}

// ---- Opening a dataset ----------------------------------------------------------------------

struct OpenDataset {
  Handle file;  // declared first: destroyed last
  Handle dataset;
  std::string where;  // "file:/dataset", for messages
  H5T_class_t type_class = H5T_NO_CLASS;
  size_t type_size = 0;
  bool is_unsigned = false;
  std::vector<hsize_t> dims;  // 1 or 2 entries

  int rank() const { return static_cast<int>(dims.size()); }
  std::string element_name(int64_t r, int64_t c) const {
    if (rank() == 1) return "element " + std::to_string(r);
    return "element (" + std::to_string(r) + ", " + std::to_string(c) + ")";
  }
};

std::string type_text(const OpenDataset& d) {
  const std::string bits = std::to_string(8 * d.type_size) + "-bit ";
  switch (d.type_class) {
    case H5T_INTEGER: return "a " + bits + (d.is_unsigned ? "unsigned" : "signed") + " integer dataset";
    case H5T_FLOAT: return "a " + bits + "floating-point dataset";
    case H5T_STRING: return "a string dataset";
    case H5T_COMPOUND: return "a compound (record) dataset";
    case H5T_ENUM: return "an enum (e.g. boolean) dataset";
    default: return "a dataset of HDF5 type class " + std::to_string(static_cast<int>(d.type_class));
  }
}

void read_type(OpenDataset& d) {
  const Handle type(H5Dget_type(d.dataset.get()), H5Tclose);
  if (!type.valid()) fail(d.where, "cannot read the dataset's type (damaged file?)");
  d.type_class = H5Tget_class(type.get());
  d.type_size = H5Tget_size(type.get());
  d.is_unsigned = d.type_class == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_NONE;
}

void read_shape(OpenDataset& d) {
  const Handle space(H5Dget_space(d.dataset.get()), H5Sclose);
  if (!space.valid()) fail(d.where, "cannot read the dataset's shape (damaged file?)");
  if (H5Sget_simple_extent_type(space.get()) == H5S_NULL) {
    fail(d.where, "expected a 1-D or 2-D dataset, found an empty (null) dataspace");
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(d.where, "cannot read the dataset's shape (damaged file?)");
  d.dims.assign(static_cast<size_t>(rank), 0);
  H5Sget_simple_extent_dims(space.get(), d.dims.data(), nullptr);
  if (rank == 0) fail(d.where, "expected a 1-D or 2-D dataset, found a scalar");
  if (rank > 2) fail(d.where, "expected a 1-D or 2-D dataset, found " + std::to_string(rank) + "-D " + shape_text(d.dims));
}

OpenDataset open_dataset(const Hdf5Spec& spec) {
  quiet_hdf5();
  OpenDataset d;
  d.file = open_file(spec);
  const std::string name = resolve_dataset(d.file.get(), spec);
  d.where = spec.file + ":" + name;
  Handle object(H5Oopen(d.file.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object.valid()) fail(d.where, "no such dataset (" + holdings(d.file.get()) + ")");
  if (H5Iget_type(object.get()) != H5I_DATASET) {
    fail(d.where, "is a group, not a dataset (" + holdings(d.file.get()) + ")");
  }
  d.dataset = std::move(object);
  read_type(d);
  read_shape(d);
  return d;
}

// ---- Reading --------------------------------------------------------------------------------

template <typename T>
Matrix<T> allocate(const OpenDataset& d) {
  const hsize_t rows = d.dims[0];
  const hsize_t cols = d.rank() == 2 ? d.dims[1] : 1;
  const hsize_t limit = static_cast<hsize_t>(std::numeric_limits<int64_t>::max()) / sizeof(T);
  const std::string too_large = "not enough memory to load " + shape_text(d.dims);
  if (rows > limit || (rows != 0 && cols > limit / rows)) fail(d.where, too_large);
  try {
    return Matrix<T>(static_cast<int64_t>(rows), static_cast<int64_t>(cols));
  } catch (const std::bad_alloc&) {
    fail(d.where, too_large);
  } catch (const std::length_error&) {
    fail(d.where, too_large);
  }
}

// HDF5 converts the stored type to `memory_type` while reading.
template <typename T>
Matrix<T> read_as(const OpenDataset& d, hid_t memory_type) {
  Matrix<T> m = allocate<T>(d);
  if (m.values.empty()) return m;
  if (H5Dread(d.dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.values.data()) < 0) {
    fail(d.where, "cannot read the data (damaged file, or compressed with a filter this HDF5 build lacks, e.g. LZF)");
  }
  return m;
}

void require_class(const OpenDataset& d, bool ok, const std::string& expected) {
  if (!ok) fail(d.where, "expected " + expected + ", found " + type_text(d));
}

// float64 -> float32 ourselves rather than through HDF5, whose overflow handling is a library
// setting; out-of-range values become an error instead of a silent clip or infinity.
Matrix<float> narrow_to_float(const OpenDataset& d, const Matrix<double>& wide) {
  Matrix<float> m(wide.rows, wide.cols);
  for (int64_t r = 0; r < wide.rows; ++r) {
    for (int64_t c = 0; c < wide.cols; ++c) {
      const double v = wide(r, c);
      m(r, c) = static_cast<float>(v);
      if (std::isinf(m(r, c)) && std::isfinite(v)) {
        fail(d.where, d.element_name(r, c) + " is " + number_text(v) + ", outside the float32 range");
      }
    }
  }
  return m;
}

Matrix<int64_t> integral_to_int64(const OpenDataset& d, const Matrix<double>& real) {
  Matrix<int64_t> m(real.rows, real.cols);
  for (int64_t r = 0; r < real.rows; ++r) {
    for (int64_t c = 0; c < real.cols; ++c) {
      const double v = real(r, c);
      // 2^63 is exact in double; int64 holds [-2^63, 2^63).
      if (!(v == std::trunc(v) && v >= -9223372036854775808.0 && v < 9223372036854775808.0)) {
        fail(d.where, d.element_name(r, c) + " is " + number_text(v) + ", expected an integer");
      }
      m(r, c) = static_cast<int64_t>(v);
    }
  }
  return m;
}

// uint64 data is read bit-for-bit into int64 storage; a value above 2^63 - 1 then shows as negative.
void check_uint64_range(const OpenDataset& d, const Matrix<int64_t>& m) {
  for (int64_t r = 0; r < m.rows; ++r) {
    for (int64_t c = 0; c < m.cols; ++c) {
      if (m(r, c) < 0) {
        fail(d.where, d.element_name(r, c) + " is " + std::to_string(static_cast<uint64_t>(m(r, c))) +
                          ", outside the int64 range");
      }
    }
  }
}

// ---- Writing --------------------------------------------------------------------------------

// HDF5 does not say why it could not write; the errno of the system call that failed is still
// set when it returns (its default driver writes with pwrite(2)), so that is the reason given.
// Callers clear errno before the HDF5 call.
[[noreturn]] void fail_write(const std::string& where) {
  const int error = errno;
  if (error != 0) throw write_error(where, error);
  fail(where, "cannot write: HDF5 could not write the file");
}

// Writes the whole HDF5 file at `path` (the temporary that write_atomically renames).
template <typename T>
void write_file(const std::string& path, const std::string& where, const std::string& name, MatrixView<T> m,
                hid_t file_type, hid_t memory_type) {
  errno = 0;
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) fail_write(where);
  Handle link_options(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(link_options.get(), 1);
  const hsize_t dims[2] = {static_cast<hsize_t>(m.rows), static_cast<hsize_t>(m.cols)};
  Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
  Handle dataset(
      H5Dcreate2(file.get(), name.c_str(), file_type, space.get(), link_options.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!dataset.valid()) fail(where, "cannot create dataset '" + name + "' (expected a name like /group/desc)");
  errno = 0;
  if (m.size() > 0 && H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.values) < 0) {
    fail_write(where);
  }
  // Everything must be closed before the file, or H5Fclose only defers the flush.
  errno = 0;
  bool closed = dataset.close();
  closed = space.close() && closed;
  closed = link_options.close() && closed;
  closed = file.close() && closed;
  if (!closed) fail_write(where);
}

template <typename T>
void write_as(const Hdf5Spec& spec, MatrixView<T> m, hid_t file_type, hid_t memory_type) {
  quiet_hdf5();
  const std::string where = hdf5_spec_text(spec);
  const std::string name = spec.dataset.empty() ? "/data" : spec.dataset;
  try {
    write_atomically(spec.file, [&](const std::string& temporary) {
      write_file(temporary, where, name, m, file_type, memory_type);
    });
  } catch (const UserError& e) {
    // write_atomically names only the file; name the whole spec, as the user typed it.
    const std::string message = e.what();
    const std::string prefix = spec.file + ": ";
    if (where == spec.file || message.compare(0, prefix.size(), prefix) != 0) throw;
    fail(where, message.substr(prefix.size()));
  }
}

}  // namespace

std::optional<Hdf5Spec> parse_hdf5_spec(const std::string& spec) {
  for (size_t end = 0; end <= spec.size(); ++end) {
    if (end < spec.size() && spec[end] != ':') continue;
    const std::string file = spec.substr(0, end);
    if (has_hdf5_extension(file)) return Hdf5Spec{file, end < spec.size() ? spec.substr(end + 1) : ""};
  }
  return std::nullopt;
}

std::string hdf5_spec_text(const Hdf5Spec& spec) {
  return spec.dataset.empty() ? spec.file : spec.file + ":" + spec.dataset;
}

Matrix<float> read_hdf5_float32(const Hdf5Spec& spec, int* file_rank) {
  const OpenDataset d = open_dataset(spec);
  require_class(d, d.type_class == H5T_FLOAT, "a floating-point dataset");
  if (file_rank) *file_rank = d.rank();
  if (d.type_size <= sizeof(float)) return read_as<float>(d, H5T_NATIVE_FLOAT);
  return narrow_to_float(d, read_as<double>(d, H5T_NATIVE_DOUBLE));
}

Matrix<double> read_hdf5_float64(const Hdf5Spec& spec, int* file_rank) {
  const OpenDataset d = open_dataset(spec);
  require_class(d, d.type_class == H5T_FLOAT || d.type_class == H5T_INTEGER, "a floating-point or integer dataset");
  if (file_rank) *file_rank = d.rank();
  return read_as<double>(d, H5T_NATIVE_DOUBLE);
}

Matrix<int64_t> read_hdf5_int64(const Hdf5Spec& spec, int* file_rank) {
  const OpenDataset d = open_dataset(spec);
  require_class(d, d.type_class == H5T_FLOAT || d.type_class == H5T_INTEGER,
                "an integer dataset (or floats with integral values)");
  if (file_rank) *file_rank = d.rank();
  if (d.type_class == H5T_FLOAT) return integral_to_int64(d, read_as<double>(d, H5T_NATIVE_DOUBLE));
  if (d.is_unsigned && d.type_size == 8) {
    Matrix<int64_t> m = read_as<int64_t>(d, H5T_NATIVE_UINT64);
    check_uint64_range(d, m);
    return m;
  }
  return read_as<int64_t>(d, H5T_NATIVE_INT64);
}

void write_hdf5(const Hdf5Spec& spec, MatrixView<float> m) {
  write_as(spec, m, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT);
}
void write_hdf5(const Hdf5Spec& spec, MatrixView<double> m) {
  write_as(spec, m, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}
void write_hdf5(const Hdf5Spec& spec, MatrixView<int64_t> m) {
  write_as(spec, m, H5T_STD_I64LE, H5T_NATIVE_INT64);
}

}  // namespace seqmatchnet
