#pragma once
// NumPy .npy files (format versions 1.0, 2.0 and 3.0), read and written without NumPy.
//
// Reading accepts little-endian numeric arrays ('<f2', '<f4', '<f8', '|i1', '<i2' ... '<u8'),
// in C order or fortran_order True, of rank 1 or 2. A 1-D array of length N becomes an [N, 1]
// matrix. What each reader accepts beyond that is listed at the function.
//
// Every failure caused by the file is a UserError with one line that starts with the path:
//   "q.npy: file not found"
//   "q.npy: not a NumPy .npy file (expected the magic bytes \x93NUMPY at the start)"
//   "q.npy: big-endian dtype '>f4' is not supported (save it with a.astype('<f4'))"
//   "q.npy: expected a float16/float32/float64 array, found dtype '<i4'"
//   "q.npy: expected a 1-D or 2-D array, found 3-D [2, 3, 4]"
//   "q.npy: truncated: header says [1800, 2048] float32 (14745600 bytes of data), file has 1000
//    bytes of data after its 128-byte header"
// Bytes after the data are ignored, as numpy.load does.
//
// Data whose dtype is already the one asked for ('<f4' read as float32, '<f8' as float64, '<i8'
// as int64) in C order (or 1-D) is read straight into the destination in one large read, with no
// per-element work: a 131 MB descriptor file then costs about what the page cache takes to copy
// it. Other dtypes and Fortran order are converted element by element in 1 MiB chunks.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "seqmatchnet/common/matrix.h"

namespace seqmatchnet {

// Reads a float16, float32 or float64 array as float32. float16 is widened exactly (subnormals,
// infinities and NaN included); a finite float64 outside the float32 range is an error naming the
// element. Integer, bool and other dtypes are errors.
// `file_rank`, when given, receives the array's rank in the file (1 or 2), so that callers that
// need a true 2-D array can tell [N] from [N, 1].
Matrix<float> read_npy_float32(const std::string& path, int* file_rank = nullptr);

// Memory a reader fills, for callers that keep the values somewhere of their own (a tensor)
// rather than in a Matrix. Called once, after the header has been checked (and `file_rank` set)
// and before any data is read, with the array's [rows, cols]; returns room for rows * cols
// values, row-major, that the reader overwrites completely, so it need not be zeroed. May throw
// (std::bad_alloc becomes the reader's "not enough memory" error); nothing is read then.
template <typename T>
using Destination = std::function<T*(int64_t rows, int64_t cols)>;

// read_npy_float32 into `destination`: the same values and errors, without a Matrix in between.
void read_npy_float32_into(const std::string& path, const Destination<float>& destination,
                           int* file_rank = nullptr);

// Reads a float (f2/f4/f8) or integer (i1/i2/i4/i8/u1/u2/u4/u8) array as float64. Integers
// beyond 2^53 are rounded to the nearest double.
Matrix<double> read_npy_float64(const std::string& path, int* file_rank = nullptr);

// Reads an integer array (i1 ... u8) as int64, or a float array whose values are all integral
// and within the int64 range. The first element that is not is named in the error:
//   "b.npy: element (3, 1) is 2.5, expected an integer"
// uint64 values above 2^63 - 1 are errors too.
Matrix<int64_t> read_npy_int64(const std::string& path, int* file_rank = nullptr);

// Writes `m` as a 2-D [rows, cols] C-order array: '<f4', '<f8' or '<i8' respectively, the data
// in one write straight from `m`'s memory. The file appears atomically (write_atomically): on
// failure `path` is untouched and no temporary is left.
// Throws UserError when the folder does not exist or the write fails.
void write_npy(const std::string& path, MatrixView<float> m);
void write_npy(const std::string& path, MatrixView<double> m);
void write_npy(const std::string& path, MatrixView<int64_t> m);

// A stack of equally sized 8-bit images, frame-major: pixel (n, y, x, c) is
// pixels[((n * height + y) * width + x) * channels + c]. Colour is RGB.
struct ImageStack {
  int64_t frames = 0, height = 0, width = 0, channels = 1;  // channels 1 (grey) or 3 (RGB)
  std::vector<uint8_t> pixels;
};

// Reads a C-order uint8 ('|u1') array [N, H, W] (grey) or [N, H, W, C] with C 1 or 3, in one
// read. Errors: "p.npy: expected a uint8 image stack [N, H, W] or [N, H, W, 3], found dtype
// '<f4'" (or "found 2-D [1800, 2048]"), "expected 1 or 3 channels ...", truncated data.
ImageStack read_npy_image_stack(const std::string& path);

// Writes `stack` as '|u1' [N, H, W] (grey) or [N, H, W, 3], atomically.
void write_npy_image_stack(const std::string& path, const ImageStack& stack);

}  // namespace seqmatchnet
