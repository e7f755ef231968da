#include "seqmatchnet/data/io/matrix_io.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/hdf5_file.h"
#include "seqmatchnet/data/io/npy.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

class MatrixIoTest : public test::TempFolderTest {
 protected:
  MatrixIoTest() : TempFolderTest("seqmatchnet_matrix_io_") {}
};

// A .npy file of dtype `descr` and shape `shape` (a Python tuple), as numpy.save writes it.
void write_raw_npy(const std::string& path, const std::string& descr, const std::string& shape,
                   const std::string& data) {
  test::write_raw_npy(path, "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }", data);
}

template <typename T>
Matrix<T> matrix(int64_t rows, int64_t cols, std::vector<T> values) {
  Matrix<T> m(rows, cols);
  m.values = std::move(values);
  return m;
}

// ---- Descriptors ----------------------------------------------------------------------------

TEST_F(MatrixIoTest, DescriptorsFromNpyCountZeroRows) {
  const auto m = matrix<float>(3, 2, {0, 0, 1, 2, 0, 0});
  write_matrix(path("q.npy"), m);
  DescriptorStats stats;
  const Matrix<float> back = read_descriptor_matrix(path("q.npy"), &stats);
  EXPECT_EQ(back.rows, 3);
  EXPECT_EQ(back.cols, 2);
  EXPECT_EQ(back.values, m.values);
  EXPECT_EQ(stats.zero_rows, 2);
  EXPECT_EQ(read_descriptor_matrix(path("q.npy")).values, m.values);  // stats are optional
}

TEST_F(MatrixIoTest, DescriptorsFromHdf5) {
  const auto m = matrix<float>(2, 3, {1, 2, 3, 4, 5, 6});
  const std::string spec = path("run.H5") + ":/features/desc";
  write_matrix(spec, m);
  DescriptorStats stats;
  const Matrix<float> back = read_descriptor_matrix(spec, &stats);
  EXPECT_EQ(back.values, m.values);
  EXPECT_EQ(stats.zero_rows, 0);
  EXPECT_EQ(read_descriptor_matrix(path("run.H5")).values, m.values);  // the only dataset
}

TEST_F(MatrixIoTest, DescriptorsFromFloat16Npy) {
  write_raw_npy(path("h.npy"), "<f2", "(1, 2)", test::raw_bytes_of(std::vector<uint16_t>{0x3C00, 0xC100}));
  EXPECT_EQ(read_descriptor_matrix(path("h.npy")).values, (std::vector<float>{1.0f, -2.5f}));
}

TEST_F(MatrixIoTest, DescriptorsMustBeFloat) {
  write_raw_npy(path("q.npy"), "<i4", "(1, 2)", test::raw_bytes_of(std::vector<int32_t>{1, 2}));
  const std::string message = error_of([&] { read_descriptor_matrix(path("q.npy")); });
  EXPECT_TRUE(contains(message, path("q.npy") + ": expected a float16/float32/float64 array, found dtype '<i4'"));
}

TEST_F(MatrixIoTest, Hdf5IntegerDatasetIsNotDescriptors) {
  write_matrix(path("i.h5") + ":/desc", matrix<int64_t>(1, 2, {1, 2}));
  const std::string spec = path("i.h5") + ":/desc";
  const std::string message = error_of([&] { read_descriptor_matrix(spec); });
  EXPECT_TRUE(contains(message, spec + ": expected a floating-point dataset, found a 64-bit signed integer dataset"));
}

TEST_F(MatrixIoTest, DescriptorRowWithNanIsNamed) {
  auto m = matrix<float>(4, 2, {1, 2, 3, 4, 5, std::nanf(""), 7, 8});
  write_matrix(path("q.npy"), m);
  const std::string message = error_of([&] { read_descriptor_matrix(path("q.npy")); });
  EXPECT_TRUE(contains(message, path("q.npy") + ": row 2 contains NaN or Inf (descriptors must be finite)"));
}

TEST_F(MatrixIoTest, DescriptorRowWithInfIsNamed) {
  auto m = matrix<float>(2, 2, {-std::numeric_limits<float>::infinity(), 2, 3, 4});
  const std::string spec = path("q.h5") + ":/d";
  write_matrix(spec, m);
  const std::string message = error_of([&] { read_descriptor_matrix(spec); });
  EXPECT_TRUE(contains(message, spec + ": row 0 contains NaN or Inf (descriptors must be finite)"));
}

TEST_F(MatrixIoTest, OneDimensionalDescriptorsAreRejected) {
  write_raw_npy(path("v.npy"), "<f4", "(3,)", test::raw_bytes_of(std::vector<float>{1, 2, 3}));
  const std::string message = error_of([&] { read_descriptor_matrix(path("v.npy")); });
  EXPECT_TRUE(contains(message, path("v.npy") + ": expected a 2-D [N, D] array, found 1-D [3]"));
}

TEST_F(MatrixIoTest, EmptyDescriptorsAreRejected) {
  write_matrix(path("e.npy"), Matrix<float>(0, 8));
  EXPECT_TRUE(contains(error_of([&] { read_descriptor_matrix(path("e.npy")); }),
                       "expected a 2-D [N, D] array with N >= 1 and D >= 1, found [0, 8]"));
}

TEST_F(MatrixIoTest, DescriptorsAreNotReadFromText) {
  const std::string p = write_file("q.csv", "1,2\n3,4\n");
  const std::string message = error_of([&] { read_descriptor_matrix(p); });
  EXPECT_TRUE(contains(message, p + ": descriptors must be a .npy file or an HDF5 dataset"));
}

TEST_F(MatrixIoTest, UnknownExtensionListsTheAcceptedForms) {
  const std::string p = write_file("q.mat", "x");
  const std::string message = error_of([&] { read_descriptor_matrix(p); });
  EXPECT_TRUE(contains(message, p + ": unsupported file type"));
  EXPECT_TRUE(contains(message, ".npy"));
  EXPECT_TRUE(contains(message, "file.h5:/group/name"));
  EXPECT_TRUE(contains(error_of([&] { read_position_matrix(p); }), ".csv/.txt"));
}

TEST_F(MatrixIoTest, MissingDescriptorFileNamesTheSpec) {
  const std::string spec = path("gone.h5") + ":/desc";
  EXPECT_TRUE(contains(error_of([&] { read_descriptor_matrix(spec); }), spec + ": file not found"));
  EXPECT_TRUE(contains(error_of([&] { read_descriptor_matrix(path("gone.npy")); }),
                       path("gone.npy") + ": file not found"));
}

TEST_F(MatrixIoTest, MissingHdf5DatasetListsWhatExists) {
  write_matrix(path("x.h5") + ":/a", matrix<float>(1, 1, {1}));
  const std::string spec = path("x.h5") + ":/desc";
  const std::string message = error_of([&] { read_descriptor_matrix(spec); });
  EXPECT_TRUE(contains(message, spec + ": no such dataset (the file holds: /a)"));
}

// read_descriptor_matrix_into into a vector, counting the calls of the destination.
struct DescriptorsInto {
  std::vector<float> values;
  int calls = 0;
  int64_t rows = 0, cols = 0;
  DescriptorStats stats;

  void read(const std::string& spec) {
    read_descriptor_matrix_into(
        spec,
        [this](int64_t r, int64_t c) {
          ++calls;
          rows = r;
          cols = c;
          values.assign(static_cast<size_t>(r * c), -1.0f);
          return values.data();
        },
        &stats);
  }
};

TEST_F(MatrixIoTest, DescriptorsIntoDestinationFromNpyAndHdf5) {
  // -0.0 is zero too: the row check looks at the bits, so it must not count the sign bit.
  const auto m = matrix<float>(3, 2, {0, -0.0f, 1, 2, 0, 0});
  for (const std::string& spec : {path("q.npy"), path("q.h5") + ":/desc"}) {
    write_matrix(spec, m);
    DescriptorsInto into;
    into.read(spec);
    EXPECT_EQ(into.calls, 1) << spec;
    EXPECT_EQ(into.rows, 3) << spec;
    EXPECT_EQ(into.cols, 2) << spec;
    EXPECT_EQ(into.values, m.values) << spec;
    EXPECT_EQ(into.stats.zero_rows, 2) << spec;
  }
}

TEST_F(MatrixIoTest, DescriptorsIntoDestinationRefuseTheShapeBeforeAskingForMemory) {
  write_raw_npy(path("v.npy"), "<f4", "(3,)", test::raw_bytes_of(std::vector<float>{1, 2, 3}));
  DescriptorsInto into;
  EXPECT_TRUE(contains(error_of([&] { into.read(path("v.npy")); }),
                       path("v.npy") + ": expected a 2-D [N, D] array, found 1-D [3]"));
  write_matrix(path("e.npy"), Matrix<float>(0, 8));
  EXPECT_TRUE(contains(error_of([&] { into.read(path("e.npy")); }), "with N >= 1 and D >= 1, found [0, 8]"));
  EXPECT_EQ(into.calls, 0);
}

TEST_F(MatrixIoTest, DescriptorsIntoDestinationNameTheFirstNonFiniteRow) {
  for (const float bad : {std::nanf(""), std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()}) {
    // The bad value sits at the end of a row longer than a vector register.
    Matrix<float> m(5, 37, 0.5f);
    m(3, 36) = bad;
    m(4, 0) = bad;
    write_matrix(path("q.npy"), m);
    DescriptorsInto into;
    const std::string message = error_of([&] { into.read(path("q.npy")); });
    EXPECT_TRUE(contains(message, path("q.npy") + ": row 3 contains NaN or Inf (descriptors must be finite)")) << message;
  }
  // The largest finite float is finite.
  write_matrix(path("max.npy"), Matrix<float>(1, 3, std::numeric_limits<float>::max()));
  DescriptorsInto into;
  into.read(path("max.npy"));
  EXPECT_EQ(into.stats.zero_rows, 0);
}

TEST_F(MatrixIoTest, WriteMatrixFromAView) {
  const std::vector<int64_t> values = {1, -2, 3, -4};
  for (const std::string& spec : {path("v.npy"), path("v.h5")}) {
    write_matrix(spec, MatrixView<int64_t>(2, 2, values.data()));
    const Matrix<double> back = read_position_matrix(spec);
    EXPECT_EQ(back.rows, 2) << spec;
    EXPECT_EQ(back.values, (std::vector<double>{1, -2, 3, -4})) << spec;
  }
}

// ---- Positions ------------------------------------------------------------------------------

TEST_F(MatrixIoTest, PositionsFromEveryFormat) {
  const auto m = matrix<double>(2, 2, {500000.5, 4000000.25, 500001.5, 4000001.25});
  write_matrix(path("p.npy"), m);
  write_matrix(path("p.h5") + ":/utm", m);
  const std::string csv = write_file("p.csv", "easting,northing\n500000.5,4000000.25\n500001.5,4000001.25\n");
  EXPECT_EQ(read_position_matrix(path("p.npy")).values, m.values);
  EXPECT_EQ(read_position_matrix(path("p.h5") + ":/utm").values, m.values);
  EXPECT_EQ(read_position_matrix(csv).values, m.values);
}

TEST_F(MatrixIoTest, IntegerFrameIndicesAreOneColumnPositions) {
  write_raw_npy(path("idx.npy"), "<i8", "(3,)", test::raw_bytes_of(std::vector<int64_t>{0, 5, 9}));
  const Matrix<double> m = read_position_matrix(path("idx.npy"));
  EXPECT_EQ(m.rows, 3);
  EXPECT_EQ(m.cols, 1);
  EXPECT_EQ(m.values, (std::vector<double>{0, 5, 9}));
}

TEST_F(MatrixIoTest, PositionsWithFiveColumnsAreRejected) {
  write_matrix(path("p.npy"), Matrix<double>(4, 5, 1.0));
  const std::string message = error_of([&] { read_position_matrix(path("p.npy")); });
  EXPECT_TRUE(contains(message,
                       path("p.npy") + ": expected [N, 1..3] positions (frame index or UTM metres), found [4, 5]"));
}

TEST_F(MatrixIoTest, NonFinitePositionRowIsNamed) {
  write_matrix(path("p.npy"), matrix<double>(3, 1, {1, 2, std::numeric_limits<double>::infinity()}));
  EXPECT_TRUE(contains(error_of([&] { read_position_matrix(path("p.npy")); }),
                       path("p.npy") + ": row 2 contains NaN or Inf (positions must be finite)"));
}

TEST_F(MatrixIoTest, TextPositionErrorsNameTheLine) {
  const std::string p = write_file("pos.csv", "1,2\n3,4\n5,6,7\n");
  EXPECT_TRUE(contains(error_of([&] { read_position_matrix(p); }), p + ":3: expected 2 numbers like line 1, found 3"));
}

// ---- Sequence bounds ------------------------------------------------------------------------

TEST_F(MatrixIoTest, SeqBoundsFromEveryFormat) {
  const auto m = matrix<int64_t>(3, 2, {0, 2, 0, 2, 2, 3});
  write_matrix(path("b.npy"), m);
  write_matrix(path("b.hdf5"), m);
  const std::string txt = write_file("b.txt", "# start end\n0 2\n0 2\n2 3\n");
  EXPECT_EQ(read_seq_bounds_matrix(path("b.npy")).values, m.values);
  EXPECT_EQ(read_seq_bounds_matrix(path("b.hdf5")).values, m.values);
  EXPECT_EQ(read_seq_bounds_matrix(txt).values, m.values);
  write_matrix(path("f.npy"), matrix<double>(1, 2, {4, 8}));  // integral floats are fine
  EXPECT_EQ(read_seq_bounds_matrix(path("f.npy")).values, (std::vector<int64_t>{4, 8}));
}

TEST_F(MatrixIoTest, SeqBoundsWithStartNotBeforeEndNameTheRow) {
  write_matrix(path("b.npy"), matrix<int64_t>(5, 2, {0, 2, 0, 2, 2, 4, 2, 4, 10, 10}));
  const std::string message = error_of([&] { read_seq_bounds_matrix(path("b.npy")); });
  EXPECT_TRUE(contains(message, path("b.npy") + ": row 4: expected 0 <= start < end, found start 10, end 10"));
}

TEST_F(MatrixIoTest, SeqBoundsWithNegativeStartAreRejected) {
  const std::string spec = path("b.h5") + ":/bounds";
  write_matrix(spec, matrix<int64_t>(2, 2, {0, 1, -1, 2}));
  EXPECT_TRUE(contains(error_of([&] { read_seq_bounds_matrix(spec); }),
                       spec + ": row 1: expected 0 <= start < end, found start -1, end 2"));
}

TEST_F(MatrixIoTest, SeqBoundsMustHaveTwoColumns) {
  write_matrix(path("b.npy"), Matrix<int64_t>(3, 3, 1));
  EXPECT_TRUE(contains(error_of([&] { read_seq_bounds_matrix(path("b.npy")); }),
                       path("b.npy") + ": expected [N, 2] sequence bounds (start, end) with N >= 1, found [3, 3]"));
  write_raw_npy(path("v.npy"), "<i8", "(2,)", test::raw_bytes_of(std::vector<int64_t>{0, 2}));
  EXPECT_TRUE(contains(error_of([&] { read_seq_bounds_matrix(path("v.npy")); }), "found 1-D [2]"));
}

TEST_F(MatrixIoTest, SeqBoundsMustBeIntegral) {
  const std::string p = write_file("b.csv", "0,2\n2,3.5\n");
  EXPECT_TRUE(contains(error_of([&] { read_seq_bounds_matrix(p); }), p + ": element (1, 1) is 3.5, expected an integer"));
  write_matrix(path("b.npy"), matrix<double>(1, 2, {0.5, 2}));
  EXPECT_TRUE(contains(error_of([&] { read_seq_bounds_matrix(path("b.npy")); }),
                       path("b.npy") + ": element (0, 0) is 0.5, expected an integer"));
}

// ---- Writing --------------------------------------------------------------------------------

TEST_F(MatrixIoTest, WriteMatrixRoundTripsEveryType) {
  const auto f = matrix<float>(1, 2, {0.25f, -8.0f});
  const auto d = matrix<double>(2, 1, {0.1, 1e200});
  const auto i = matrix<int64_t>(1, 3, {-1, 0, int64_t{1} << 60});
  write_matrix(path("f.npy"), f);
  write_matrix(path("d.npy"), d);
  write_matrix(path("i.npy"), i);
  write_matrix(path("all.h5") + ":/f", f);  // each write replaces the file
  EXPECT_EQ(read_npy_float32(path("f.npy")).values, f.values);
  EXPECT_EQ(read_npy_float64(path("d.npy")).values, d.values);
  EXPECT_EQ(read_npy_int64(path("i.npy")).values, i.values);
  EXPECT_EQ(read_hdf5_float32({path("all.h5"), "/f"}).values, f.values);
  write_matrix(path("d.h5"), d);
  write_matrix(path("i.h5") + ":g/i", i);
  EXPECT_EQ(read_hdf5_float64({path("d.h5"), "/data"}).values, d.values);
  EXPECT_EQ(read_hdf5_int64({path("i.h5"), "/g/i"}).values, i.values);
}

TEST_F(MatrixIoTest, WriteToTextIsRefused) {
  const std::string p = path("out.csv");
  const std::string message = error_of([&] { write_matrix(p, Matrix<double>(1, 1, 1.0)); });
  EXPECT_TRUE(contains(message, p + ": cannot write this file type; expected a .npy file or an HDF5 dataset"));
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(MatrixIoTest, WriteIntoMissingFolderLeavesNothingBehind) {
  const std::string npy = path("missing/out.npy");
  const std::string h5 = path("missing/out.h5") + ":/d";
  EXPECT_TRUE(contains(error_of([&] { write_matrix(npy, Matrix<float>(2, 2, 1.0f)); }), npy + ": cannot write"));
  EXPECT_TRUE(contains(error_of([&] { write_matrix(h5, Matrix<int64_t>(2, 2, 1)); }), h5 + ": cannot write"));
  EXPECT_EQ(files_in_dir(), 0u);
}

}  // namespace
}  // namespace seqmatchnet
