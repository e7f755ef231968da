#pragma once
// Reading and writing the matrices the program consumes and produces, whatever the file type.
//
// A "spec" is what the user typed for a file:
//   q.npy                      NumPy array (npy.h)
//   pos.csv, pos.txt           numeric text table (text_matrix.h); read only
//   run.h5:/group/desc         HDF5 dataset (hdf5_file.h); also .hdf5 / .he5;
//   run.h5                     the file's only dataset (read) or "/data" (write)
// Extensions are matched case-insensitively. Every UserError these functions throw contains the
// spec as typed; an unknown extension is an error listing the accepted forms.
// Row and element indices in messages count from 0, as in NumPy; text line numbers from 1.

#include <cstdint>
#include <string>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/io/npy.h"

namespace seqmatchnet {

struct DescriptorStats {
  int64_t zero_rows = 0;  // rows whose values are all 0 (accepted, but worth a warning)
};

// Reads per-frame descriptors: an [N, D] float32 matrix from a .npy file or HDF5 dataset stored
// as float16/32/64 (text tables are refused). Requires a true 2-D array (a 1-D [N] array is an
// error, not [N, 1]), N >= 1, D >= 1, every value finite:
//   "q.npy: expected a 2-D [N, D] array, found 1-D [1800]"
//   "q.npy: row 17 contains NaN or Inf (descriptors must be finite)"
// All-zero rows are accepted and counted into `stats` when given.
Matrix<float> read_descriptor_matrix(const std::string& spec, DescriptorStats* stats = nullptr);

// read_descriptor_matrix into memory `destination` provides (npy.h), for callers that keep the
// descriptors in a tensor: the same checks and errors. The shape is checked before `destination`
// is called. A .npy file is read straight into that memory; an HDF5 dataset is read into a
// Matrix and copied.
void read_descriptor_matrix_into(const std::string& spec, const Destination<float>& destination,
                                 DescriptorStats* stats = nullptr);

// Reads per-frame positions as [N, P] float64, P in 1..3 (a frame index, or UTM easting/northing
// [/altitude] in metres), from .npy (float or integer), .csv/.txt, or HDF5. A 1-D array becomes
// [N, 1]. Requires N >= 1 and finite values:
//   "pos.npy: expected [N, 1..3] positions (frame index or UTM metres), found [1800, 5]"
Matrix<double> read_position_matrix(const std::string& spec);

// Reads sequence bounds as [N, 2] int64 from any of the formats: row i holds [start, end) of the
// sequence frame i belongs to. Values must be integral; each row must satisfy 0 <= start < end:
//   "b.npy: row 4: expected 0 <= start < end, found start 10, end 10"
// Whether frame i lies inside its row is left to the caller, which knows i.
Matrix<int64_t> read_seq_bounds_matrix(const std::string& spec);

// Writes `m` (a Matrix, or a view of a tensor's memory) to a .npy file or an HDF5 dataset
// (float32 / float64 / int64), atomically. Any other spec is an error naming the accepted forms.
void write_matrix(const std::string& spec, MatrixView<float> m);
void write_matrix(const std::string& spec, MatrixView<double> m);
void write_matrix(const std::string& spec, MatrixView<int64_t> m);

}  // namespace seqmatchnet
