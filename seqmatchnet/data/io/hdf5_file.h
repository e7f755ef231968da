#pragma once
// Matrices stored as datasets of HDF5 files, named on the command line as "file.h5:/group/name".
//
// Reading accepts 1-D and 2-D datasets (a 1-D dataset of length N becomes an [N, 1] matrix);
// HDF5 converts the stored number type to the one asked for. When the spec names no dataset
// ("file.h5"), the file must hold exactly one dataset anywhere in its group tree.
//
// Every failure caused by the file is a UserError with one line that starts with "file" or
// "file:dataset" as given:
//   "x.h5: file not found"
//   "x.h5: not an HDF5 file"
//   "x.h5:/desc: no such dataset (the file holds: /a, /g/b)"
//   "x.h5:/g: is a group, not a dataset (the file holds: /a, /g/b)"
//   "x.h5: holds 2 datasets (/a, /g/b); name one, e.g. x.h5:/a"
//   "x.h5:/desc: expected a 1-D or 2-D dataset, found 3-D [2, 3, 4]"
//   "x.h5:/desc: expected a floating-point dataset, found a 32-bit signed integer dataset"
// The HDF5 library never prints its own error stack (its automatic printing is switched off).
// The HDF5 C library used here is the serial build: call these from one thread at a time.

#include <cstdint>
#include <optional>
#include <string>

#include "seqmatchnet/common/matrix.h"

namespace seqmatchnet {

struct Hdf5Spec {
  std::string file;     // path of the .h5 / .hdf5 / .he5 file
  std::string dataset;  // e.g. "/group/desc"; empty: the file's only dataset (read) or "/data" (write)
};

// "run/a.h5:/group/desc" -> {"run/a.h5", "/group/desc"}; "a.h5" or "a.h5:" -> {"a.h5", ""}.
// The file part must end in .h5, .hdf5 or .he5 (any case); the first such ending that is followed
// by ':' or the end of the string splits file from dataset. Anything else -> nullopt.
std::optional<Hdf5Spec> parse_hdf5_spec(const std::string& spec);

// "file" or "file:dataset", as used at the start of error messages.
std::string hdf5_spec_text(const Hdf5Spec& spec);

// Reads a floating-point dataset (any width; 64-bit values outside the float32 range are an
// error naming the element). Integer and other datasets are errors.
// `file_rank`, when given, receives the dataset's rank (1 or 2), so that callers that need a
// true 2-D array can tell [N] from [N, 1].
Matrix<float> read_hdf5_float32(const Hdf5Spec& spec, int* file_rank = nullptr);

// Reads a floating-point or integer dataset as float64.
Matrix<double> read_hdf5_float64(const Hdf5Spec& spec, int* file_rank = nullptr);

// Reads an integer dataset as int64 (uint64 values above 2^63 - 1 are errors), or a
// floating-point dataset whose values are all integral (the first one that is not is named).
Matrix<int64_t> read_hdf5_int64(const Hdf5Spec& spec, int* file_rank = nullptr);

// Writes a new file `spec.file` holding one 2-D [rows, cols] dataset `spec.dataset` ("/data"
// when empty; missing groups are created): IEEE float32 / float64 / int64, little-endian.
// An existing file is replaced, atomically (write_atomically): on failure it is untouched and no
// temporary is left. Throws UserError when the folder does not exist or HDF5 cannot write.
void write_hdf5(const Hdf5Spec& spec, MatrixView<float> m);
void write_hdf5(const Hdf5Spec& spec, MatrixView<double> m);
void write_hdf5(const Hdf5Spec& spec, MatrixView<int64_t> m);

}  // namespace seqmatchnet
