#include "seqmatchnet/data/io/npy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "seqmatchnet/common/error.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

// A fresh folder per test, removed afterwards.
class NpyTest : public test::TempFolderTest {
 protected:
  NpyTest() : TempFolderTest("seqmatchnet_npy_") {}
};

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
std::string raw(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

std::string header_dict(const std::string& descr, bool fortran, const std::string& shape) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape +
         ", }";
}

// The bytes numpy.save would write for this header dictionary and data, in format `major`.0.
std::string npy_bytes(const std::string& dict, const std::string& data, int major = 1) {
  const size_t preamble = major == 1 ? 10 : 12;
  std::string header = dict;
  header += std::string((64 - (preamble + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  const auto length = static_cast<uint32_t>(header.size());
  for (size_t i = 0; i < preamble - 8; ++i) out += static_cast<char>((length >> (8 * i)) & 0xff);
  return out + header + data;
}

TEST_F(NpyTest, Float32RoundTripKeepsExactValuesAndAlignsData) {
  Matrix<float> m(2, 3);
  m.values = {1.5f, -0.0f, 3.25e-8f, std::numeric_limits<float>::max(), -7.0f, 1.0f / 3.0f};
  write_npy(path("a.npy"), m);

  const std::string bytes = read_bytes(path("a.npy"));
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  const size_t header_length = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
  EXPECT_EQ((10 + header_length) % 64, 0u);
  EXPECT_TRUE(contains(bytes.substr(10, header_length), "'descr': '<f4'"));
  EXPECT_TRUE(contains(bytes.substr(10, header_length), "'shape': (2, 3)"));

  int rank = 0;
  const Matrix<float> back = read_npy_float32(path("a.npy"), &rank);
  EXPECT_EQ(rank, 2);
  EXPECT_EQ(back.rows, 2);
  EXPECT_EQ(back.cols, 3);
  EXPECT_EQ(back.values, m.values);
  EXPECT_TRUE(std::signbit(back(0, 1)));
}

TEST_F(NpyTest, Float64RoundTrip) {
  Matrix<double> m(3, 1);
  m.values = {0.1, -1e300, 123456789.123456789};
  write_npy(path("d.npy"), m);
  const Matrix<double> back = read_npy_float64(path("d.npy"));
  EXPECT_EQ(back.rows, 3);
  EXPECT_EQ(back.cols, 1);
  EXPECT_EQ(back.values, m.values);
  EXPECT_TRUE(contains(read_bytes(path("d.npy")), "'descr': '<f8'"));
}

TEST_F(NpyTest, Int64RoundTrip) {
  Matrix<int64_t> m(2, 2);
  m.values = {0, -5, (int64_t{1} << 62) + 1, std::numeric_limits<int64_t>::min()};
  write_npy(path("i.npy"), m);
  const Matrix<int64_t> back = read_npy_int64(path("i.npy"));
  EXPECT_EQ(back.rows, 2);
  EXPECT_EQ(back.cols, 2);
  EXPECT_EQ(back.values, m.values);
  EXPECT_TRUE(contains(read_bytes(path("i.npy")), "'descr': '<i8'"));
}

TEST_F(NpyTest, EmptyMatrixRoundTripKeepsColumns) {
  write_npy(path("e.npy"), Matrix<float>(0, 4));
  const Matrix<float> back = read_npy_float32(path("e.npy"));
  EXPECT_EQ(back.rows, 0);
  EXPECT_EQ(back.cols, 4);
}

TEST_F(NpyTest, OverwritesAnExistingFile) {
  write_npy(path("a.npy"), Matrix<double>(1, 1, 1.0));
  write_npy(path("a.npy"), Matrix<double>(2, 1, 2.0));
  const Matrix<double> back = read_npy_float64(path("a.npy"));
  EXPECT_EQ(back.rows, 2);
  EXPECT_EQ(back(1, 0), 2.0);
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(NpyTest, Float16IsWidenedExactly) {
  // 1.0, -2.5, 65504 (largest half), 2^-24 (smallest subnormal), 2^-15 (subnormal), -0, +inf, NaN
  const std::vector<uint16_t> halves = {0x3C00, 0xC100, 0x7BFF, 0x0001, 0x0200, 0x8000, 0x7C00, 0x7E00};
  write_bytes(path("h.npy"), npy_bytes(header_dict("<f2", false, "(8,)"), raw(halves)));
  int rank = 0;
  const Matrix<float> m = read_npy_float32(path("h.npy"), &rank);
  EXPECT_EQ(rank, 1);
  ASSERT_EQ(m.rows, 8);
  ASSERT_EQ(m.cols, 1);
  EXPECT_EQ(m(0, 0), 1.0f);
  EXPECT_EQ(m(1, 0), -2.5f);
  EXPECT_EQ(m(2, 0), 65504.0f);
  EXPECT_EQ(m(3, 0), std::ldexp(1.0f, -24));
  EXPECT_EQ(m(4, 0), std::ldexp(1.0f, -15));
  EXPECT_EQ(m(5, 0), 0.0f);
  EXPECT_TRUE(std::signbit(m(5, 0)));
  EXPECT_EQ(m(6, 0), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(m(7, 0)));
}

TEST_F(NpyTest, Float64FileReadAsFloat32) {
  const std::vector<double> values = {0.5, -3.0, 1e-3, 2e38};
  write_bytes(path("d.npy"), npy_bytes(header_dict("<f8", false, "(2, 2)"), raw(values)));
  const Matrix<float> m = read_npy_float32(path("d.npy"));
  ASSERT_EQ(m.rows, 2);
  ASSERT_EQ(m.cols, 2);
  EXPECT_EQ(m(0, 0), 0.5f);
  EXPECT_EQ(m(0, 1), -3.0f);
  EXPECT_EQ(m(1, 0), static_cast<float>(1e-3));
  EXPECT_EQ(m(1, 1), static_cast<float>(2e38));
}

TEST_F(NpyTest, Float64OutsideFloat32RangeIsAnError) {
  const std::vector<double> values = {1.0, 2.0, 1e300, 4.0};
  write_bytes(path("big.npy"), npy_bytes(header_dict("<f8", false, "(2, 2)"), raw(values)));
  const std::string message = error_of([&] { read_npy_float32(path("big.npy")); });
  EXPECT_TRUE(contains(message, "big.npy"));
  EXPECT_TRUE(contains(message, "element (1, 0)"));
  EXPECT_TRUE(contains(message, "outside the float32 range"));
}

TEST_F(NpyTest, FortranOrderPlacesElementsByColumn) {
  // Column-major bytes of [[0, 1, 2], [10, 11, 12]].
  const std::vector<float> column_major = {0, 10, 1, 11, 2, 12};
  write_bytes(path("f.npy"), npy_bytes(header_dict("<f4", true, "(2, 3)"), raw(column_major)));
  const Matrix<float> m = read_npy_float32(path("f.npy"));
  ASSERT_EQ(m.rows, 2);
  ASSERT_EQ(m.cols, 3);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(m(r, c), 10.0f * r + c) << "(" << r << ", " << c << ")";
  }
  const Matrix<int64_t> i = read_npy_int64(path("f.npy"));
  EXPECT_EQ(i(1, 2), 12);
  EXPECT_EQ(i(0, 2), 2);
}

TEST_F(NpyTest, OneDimensionalBecomesAColumn) {
  write_bytes(path("v.npy"), npy_bytes(header_dict("<i4", false, "(3,)"), raw(std::vector<int32_t>{7, -8, 9})));
  int rank = 0;
  const Matrix<double> m = read_npy_float64(path("v.npy"), &rank);
  EXPECT_EQ(rank, 1);
  ASSERT_EQ(m.rows, 3);
  ASSERT_EQ(m.cols, 1);
  EXPECT_EQ(m.values, (std::vector<double>{7, -8, 9}));
}

TEST_F(NpyTest, Version2And3HeadersAreRead) {
  const std::vector<float> values = {1, 2, 3, 4, 5, 6};
  write_bytes(path("v2.npy"), npy_bytes(header_dict("<f4", false, "(3, 2)"), raw(values), 2));
  write_bytes(path("v3.npy"), npy_bytes(header_dict("<f4", false, "(3, 2)"), raw(values), 3));
  for (const char* name : {"v2.npy", "v3.npy"}) {
    const Matrix<float> m = read_npy_float32(path(name));
    EXPECT_EQ(m.rows, 3) << name;
    EXPECT_EQ(m.cols, 2) << name;
    EXPECT_EQ(m.values, values) << name;
  }
}

TEST_F(NpyTest, HeaderVariantsNumpyHasWritten) {
  // Older NumPy: no trailing comma, Python 2 long suffixes, keys in another order.
  const std::string dict = "{'shape': (2L, 1L), 'fortran_order': False, 'descr': '<f4'}";
  write_bytes(path("old.npy"), npy_bytes(dict, raw(std::vector<float>{4, 5})));
  const Matrix<float> m = read_npy_float32(path("old.npy"));
  EXPECT_EQ(m.rows, 2);
  EXPECT_EQ(m.values, (std::vector<float>{4, 5}));
}

TEST_F(NpyTest, IntegerDtypesReadAsFloat64AndInt64) {
  write_bytes(path("i1.npy"), npy_bytes(header_dict("|i1", false, "(2,)"), raw(std::vector<int8_t>{-128, 127})));
  write_bytes(path("u1.npy"), npy_bytes(header_dict("|u1", false, "(2,)"), raw(std::vector<uint8_t>{0, 255})));
  write_bytes(path("i2.npy"), npy_bytes(header_dict("<i2", false, "(2,)"), raw(std::vector<int16_t>{-300, 300})));
  write_bytes(path("u2.npy"), npy_bytes(header_dict("<u2", false, "(2,)"), raw(std::vector<uint16_t>{1, 65535})));
  write_bytes(path("u4.npy"),
              npy_bytes(header_dict("<u4", false, "(2,)"), raw(std::vector<uint32_t>{0, 4000000000u})));
  write_bytes(path("u8.npy"), npy_bytes(header_dict("<u8", false, "(2,)"),
                                        raw(std::vector<uint64_t>{3, uint64_t{1} << 62})));
  EXPECT_EQ(read_npy_float64(path("i1.npy")).values, (std::vector<double>{-128, 127}));
  EXPECT_EQ(read_npy_float64(path("u1.npy")).values, (std::vector<double>{0, 255}));
  EXPECT_EQ(read_npy_float64(path("i2.npy")).values, (std::vector<double>{-300, 300}));
  EXPECT_EQ(read_npy_float64(path("u2.npy")).values, (std::vector<double>{1, 65535}));
  EXPECT_EQ(read_npy_int64(path("u4.npy")).values, (std::vector<int64_t>{0, 4000000000}));
  EXPECT_EQ(read_npy_int64(path("u8.npy")).values, (std::vector<int64_t>{3, int64_t{1} << 62}));
}

TEST_F(NpyTest, Int64FromIntegralFloats) {
  write_bytes(path("f.npy"), npy_bytes(header_dict("<f8", false, "(1, 3)"), raw(std::vector<double>{0, -4, 1e15})));
  EXPECT_EQ(read_npy_int64(path("f.npy")).values, (std::vector<int64_t>{0, -4, 1000000000000000}));
}

TEST_F(NpyTest, Int64FromNonIntegralFloatNamesTheElement) {
  write_bytes(path("b.npy"),
              npy_bytes(header_dict("<f4", false, "(2, 2)"), raw(std::vector<float>{0, 10, 10, 2.5f})));
  const std::string message = error_of([&] { read_npy_int64(path("b.npy")); });
  EXPECT_TRUE(contains(message, "b.npy"));
  EXPECT_TRUE(contains(message, "element (1, 1) is 2.5, expected an integer"));
}

TEST_F(NpyTest, Uint64AboveInt64RangeIsAnError) {
  write_bytes(path("u.npy"), npy_bytes(header_dict("<u8", false, "(1,)"), raw(std::vector<uint64_t>{~uint64_t{0}})));
  const std::string message = error_of([&] { read_npy_int64(path("u.npy")); });
  EXPECT_TRUE(contains(message, "u.npy"));
  EXPECT_TRUE(contains(message, "outside the int64 range"));
}

TEST_F(NpyTest, MissingFile) {
  const std::string message = error_of([&] { read_npy_float32(path("nope.npy")); });
  EXPECT_TRUE(contains(message, "nope.npy: file not found"));
}

TEST_F(NpyTest, FolderInsteadOfFile) {
  fs::create_directories(path("dir.npy"));
  const std::string message = error_of([&] { read_npy_float64(path("dir.npy")); });
  EXPECT_TRUE(contains(message, "dir.npy"));
  EXPECT_TRUE(contains(message, "is a folder"));
}

TEST_F(NpyTest, TruncatedDataSaysWhatTheHeaderPromised) {
  write_bytes(path("q.npy"), npy_bytes(header_dict("<f4", false, "(1800, 2048)"), std::string(1000, '\0')));
  const std::string message = error_of([&] { read_npy_float32(path("q.npy")); });
  EXPECT_TRUE(contains(message, "q.npy: truncated"));
  EXPECT_TRUE(contains(message, "[1800, 2048] float32 (14745600 bytes of data)"));
  EXPECT_TRUE(contains(message, "file has 1000 bytes"));
}

TEST_F(NpyTest, TruncatedHeader) {
  std::string bytes = npy_bytes(header_dict("<f4", false, "(2, 2)"), "");
  write_bytes(path("t.npy"), bytes.substr(0, 30));
  const std::string message = error_of([&] { read_npy_float32(path("t.npy")); });
  EXPECT_TRUE(contains(message, "t.npy: truncated"));
  write_bytes(path("t2.npy"), bytes.substr(0, 7));
  EXPECT_TRUE(contains(error_of([&] { read_npy_float32(path("t2.npy")); }), "t2.npy: truncated"));
}

TEST_F(NpyTest, AbsurdShapeIsTruncationNotACrash) {
  write_bytes(path("huge.npy"),
              npy_bytes(header_dict("<f8", false, "(9223372036854775807, 9223372036854775807)"), "12345678"));
  const std::string message = error_of([&] { read_npy_float64(path("huge.npy")); });
  EXPECT_TRUE(contains(message, "huge.npy: truncated"));
  EXPECT_TRUE(contains(message, "more than 2^63"));
}

TEST_F(NpyTest, WrongMagic) {
  write_bytes(path("x.npy"), "this is a text file, not an array\n");
  const std::string message = error_of([&] { read_npy_float32(path("x.npy")); });
  EXPECT_TRUE(contains(message, "x.npy: not a NumPy .npy file"));
  write_bytes(path("z.npy"), std::string("PK\x03\x04", 4) + std::string(40, '\0'));
  EXPECT_TRUE(contains(error_of([&] { read_npy_float32(path("z.npy")); }), ".npz"));
}

TEST_F(NpyTest, UnsupportedVersion) {
  std::string bytes = npy_bytes(header_dict("<f4", false, "(1,)"), raw(std::vector<float>{1}));
  bytes[6] = 4;
  write_bytes(path("v4.npy"), bytes);
  const std::string message = error_of([&] { read_npy_float32(path("v4.npy")); });
  EXPECT_TRUE(contains(message, "v4.npy"));
  EXPECT_TRUE(contains(message, "unsupported .npy format version 4.0"));
}

TEST_F(NpyTest, DamagedHeader) {
  write_bytes(path("d.npy"), npy_bytes("{'descr': '<f4', 'fortran_order': Maybe, 'shape': (1,), }", "abcd"));
  const std::string message = error_of([&] { read_npy_float32(path("d.npy")); });
  EXPECT_TRUE(contains(message, "d.npy: damaged .npy header"));
  write_bytes(path("s.npy"), npy_bytes("{'descr': '<f4', 'fortran_order': False}", "abcd"));
  EXPECT_TRUE(contains(error_of([&] { read_npy_float32(path("s.npy")); }), "no 'shape' entry"));
}

TEST_F(NpyTest, IntegerDtypeIsNotAFloatArray) {
  write_bytes(path("q.npy"), npy_bytes(header_dict("<i4", false, "(2,)"), raw(std::vector<int32_t>{1, 2})));
  const std::string message = error_of([&] { read_npy_float32(path("q.npy")); });
  EXPECT_TRUE(contains(message, "q.npy: expected a float16/float32/float64 array, found dtype '<i4'"));
}

TEST_F(NpyTest, BoolAndComplexAreRejected) {
  write_bytes(path("b.npy"), npy_bytes(header_dict("|b1", false, "(2,)"), "\x01\x00"));
  EXPECT_TRUE(contains(error_of([&] { read_npy_int64(path("b.npy")); }),
                       "b.npy: expected an integer array (or floats with integral values), found dtype '|b1'"));
  write_bytes(path("c.npy"), npy_bytes(header_dict("<c8", false, "(1,)"), std::string(8, '\0')));
  EXPECT_TRUE(contains(error_of([&] { read_npy_float64(path("c.npy")); }),
                       "c.npy: expected a float or integer array, found dtype '<c8'"));
}

TEST_F(NpyTest, StructuredDtypeIsRejected) {
  write_bytes(path("r.npy"),
              npy_bytes("{'descr': [('x', '<f4'), ('y', '<f4')], 'fortran_order': False, 'shape': (1,), }",
                        std::string(8, '\0')));
  const std::string message = error_of([&] { read_npy_float64(path("r.npy")); });
  EXPECT_TRUE(contains(message, "r.npy"));
  EXPECT_TRUE(contains(message, "structured dtype"));
}

TEST_F(NpyTest, BigEndianIsRejected) {
  write_bytes(path("be.npy"), npy_bytes(header_dict(">f4", false, "(1,)"), std::string(4, '\0')));
  const std::string message = error_of([&] { read_npy_float32(path("be.npy")); });
  EXPECT_TRUE(contains(message, "be.npy: big-endian dtype '>f4' is not supported"));
  EXPECT_TRUE(contains(message, "astype('<f4')"));
}

TEST_F(NpyTest, ThreeDimensionalIsRejected) {
  write_bytes(path("c.npy"), npy_bytes(header_dict("<f4", false, "(2, 3, 4)"), std::string(96, '\0')));
  const std::string message = error_of([&] { read_npy_float32(path("c.npy")); });
  EXPECT_TRUE(contains(message, "c.npy: expected a 1-D or 2-D array, found 3-D [2, 3, 4]"));
  write_bytes(path("s.npy"), npy_bytes(header_dict("<f4", false, "()"), std::string(4, '\0')));
  EXPECT_TRUE(contains(error_of([&] { read_npy_float32(path("s.npy")); }), "found 0-D []"));
}

// ---- Reading into caller memory (read_npy_float32_into) -------------------------------------

// IEEE half bits of an integer |v| <= 2048, which float16 holds exactly.
uint16_t half_of_integer(int v) {
  if (v == 0) return 0;
  const uint16_t sign = v < 0 ? 0x8000 : 0;
  const int magnitude = std::abs(v);
  int exponent = 0;
  while ((magnitude >> (exponent + 1)) != 0) ++exponent;
  const int mantissa = ((magnitude << 10) >> exponent) & 0x3ff;
  return static_cast<uint16_t>(sign | ((exponent + 15) << 10) | mantissa);
}

// The value of element (r, c) in the files below: an integer that float16 holds exactly.
float pattern(int64_t r, int64_t c) { return static_cast<float>((r * 37 + c * 11) % 2001 - 1000); }

// A rows x cols array of pattern() as the bytes of `descr` ("<f2", "<f4" or "<f8"), in C or
// Fortran order.
std::string pattern_bytes(const std::string& descr, bool fortran, int64_t rows, int64_t cols) {
  std::string out;
  for (int64_t i = 0; i < rows * cols; ++i) {
    const int64_t r = fortran ? i % rows : i / cols;
    const int64_t c = fortran ? i / rows : i % cols;
    const float v = pattern(r, c);
    if (descr == "<f2") out += raw(std::vector<uint16_t>{half_of_integer(static_cast<int>(v))});
    if (descr == "<f4") out += raw(std::vector<float>{v});
    if (descr == "<f8") out += raw(std::vector<double>{v});
  }
  return out;
}

TEST_F(NpyTest, IntoDestinationMatchesTheMatrixReaderForEveryFloatWidthAndOrder) {
  // 600 x 500 crosses the converting path's 1 MiB chunks for every width.
  const int64_t rows = 600, cols = 500;
  for (const std::string descr : {"<f2", "<f4", "<f8"}) {
    for (const bool fortran : {false, true}) {
      const std::string name = descr.substr(1) + (fortran ? "_f.npy" : "_c.npy");
      const std::string shape = "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
      write_bytes(path(name), npy_bytes(header_dict(descr, fortran, shape), pattern_bytes(descr, fortran, rows, cols)));
      std::vector<float> into;
      int calls = 0, rank = 0;
      read_npy_float32_into(
          path(name),
          [&](int64_t r, int64_t c) {
            ++calls;
            EXPECT_EQ(r, rows);
            EXPECT_EQ(c, cols);
            into.assign(static_cast<size_t>(r * c), std::numeric_limits<float>::quiet_NaN());
            return into.data();
          },
          &rank);
      EXPECT_EQ(calls, 1) << name;
      EXPECT_EQ(rank, 2) << name;
      const Matrix<float> m = read_npy_float32(path(name));
      EXPECT_EQ(into, m.values) << name;
      int64_t wrong = 0;
      for (int64_t r = 0; r < rows; ++r) {
        for (int64_t c = 0; c < cols; ++c) wrong += into[static_cast<size_t>(r * cols + c)] != pattern(r, c);
      }
      EXPECT_EQ(wrong, 0) << name;
    }
  }
}

TEST_F(NpyTest, IntoDestinationReadsOneDimensionalFortranArraysAsAColumn) {
  write_bytes(path("v.npy"), npy_bytes(header_dict("<f4", true, "(3,)"), raw(std::vector<float>{1, 2, 3})));
  std::vector<float> into;
  int rank = 0;
  read_npy_float32_into(
      path("v.npy"),
      [&](int64_t r, int64_t c) {
        into.resize(static_cast<size_t>(r * c));
        return into.data();
      },
      &rank);
  EXPECT_EQ(rank, 1);
  EXPECT_EQ(into, (std::vector<float>{1, 2, 3}));
}

TEST_F(NpyTest, FastPathsKeepTheExactBitsOfFloat64AndInt64) {
  // Fortran-order 2-D data goes through the converting path, C-order through the one-read path:
  // both must give the same exact values.
  const std::vector<double> doubles = {0.1, -1e300, 5e-324, 3.0, -0.0, 1.0 / 3.0};
  const std::vector<double> doubles_column_major = {0.1, 3.0, -1e300, -0.0, 5e-324, 1.0 / 3.0};
  write_bytes(path("c.npy"), npy_bytes(header_dict("<f8", false, "(2, 3)"), raw(doubles)));
  write_bytes(path("f.npy"), npy_bytes(header_dict("<f8", true, "(2, 3)"), raw(doubles_column_major)));
  EXPECT_EQ(read_npy_float64(path("c.npy")).values, doubles);
  EXPECT_EQ(read_npy_float64(path("f.npy")).values, doubles);
  const std::vector<int64_t> ints = {std::numeric_limits<int64_t>::min(), -1, 0, (int64_t{1} << 53) + 1};
  write_bytes(path("i.npy"), npy_bytes(header_dict("<i8", false, "(4,)"), raw(ints)));
  EXPECT_EQ(read_npy_int64(path("i.npy")).values, ints);
}

TEST_F(NpyTest, IntoDestinationIsNotAskedForMemoryWhenTheFileIsBad) {
  int calls = 0;
  const Destination<float> count_calls = [&](int64_t, int64_t) -> float* {
    ++calls;
    return nullptr;
  };
  write_bytes(path("q.npy"), npy_bytes(header_dict("<f4", false, "(1800, 2048)"), std::string(1000, '\0')));
  const std::string truncated = error_of([&] { read_npy_float32_into(path("q.npy"), count_calls); });
  EXPECT_TRUE(contains(truncated, "q.npy: truncated: header says [1800, 2048] float32 (14745600 bytes of data)"));
  EXPECT_EQ(truncated.find('\n'), std::string::npos) << truncated;

  write_bytes(path("be.npy"), npy_bytes(header_dict(">f4", false, "(2, 2)"), std::string(16, '\0')));
  const std::string big_endian = error_of([&] { read_npy_float32_into(path("be.npy"), count_calls); });
  EXPECT_TRUE(contains(big_endian, "be.npy: big-endian dtype '>f4' is not supported"));

  write_bytes(path("i.npy"), npy_bytes(header_dict("<i4", false, "(2,)"), std::string(8, '\0')));
  EXPECT_TRUE(contains(error_of([&] { read_npy_float32_into(path("i.npy"), count_calls); }),
                       "i.npy: expected a float16/float32/float64 array, found dtype '<i4'"));
  EXPECT_EQ(calls, 0);
}

TEST_F(NpyTest, IntoDestinationOutOfMemoryIsAUserError) {
  write_bytes(path("a.npy"), npy_bytes(header_dict("<f4", false, "(2, 3)"), std::string(24, '\0')));
  const std::string message = error_of([&] {
    read_npy_float32_into(path("a.npy"), [](int64_t, int64_t) -> float* { throw std::bad_alloc(); });
  });
  EXPECT_TRUE(contains(message, "a.npy: not enough memory to load [2, 3] float32"));
}

TEST_F(NpyTest, WritesFromAViewOfSomeoneElsesMemory) {
  const std::vector<float> values = {1, 2, 3, 4, 5, 6};
  write_npy(path("v.npy"), MatrixView<float>(3, 2, values.data()));
  const Matrix<float> back = read_npy_float32(path("v.npy"));
  EXPECT_EQ(back.rows, 3);
  EXPECT_EQ(back.cols, 2);
  EXPECT_EQ(back.values, values);
}

TEST_F(NpyTest, WriteIntoMissingFolderLeavesNothingBehind) {
  const std::string target = path("missing/out.npy");
  const std::string message = error_of([&] { write_npy(target, Matrix<float>(2, 2, 1.0f)); });
  EXPECT_TRUE(contains(message, "out.npy"));
  EXPECT_TRUE(contains(message, "does not exist"));
  EXPECT_FALSE(fs::exists(path("missing")));
  EXPECT_EQ(files_in_dir(), 0u);
}

}  // namespace
}  // namespace seqmatchnet
