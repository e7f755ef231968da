#include "seqmatchnet/data/io/hdf5_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "seqmatchnet/common/error.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;

class Hdf5FileTest : public test::TempFolderTest {
 protected:
  Hdf5FileTest() : TempFolderTest("seqmatchnet_hdf5_") {}
  void SetUp() override {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    TempFolderTest::SetUp();
  }
};

// Adds dataset `name` (intermediate groups created) of `file_type` to `file`, creating the file
// if needed: the raw HDF5 API, so that tests can build what write_hdf5 never writes.
void add_dataset(const std::string& file, const std::string& name, hid_t file_type, hid_t memory_type,
                 const std::vector<hsize_t>& dims, const void* data) {
  const hid_t f = fs::exists(file) ? H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                                   : H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f, name.c_str(), file_type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  ASSERT_GE(H5Dwrite(d, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Pclose(lcpl);
  H5Fclose(f);
}

void add_group(const std::string& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gcreate2(f, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(g, 0);
  H5Gclose(g);
  H5Fclose(f);
}

TEST(Hdf5SpecTest, SplitsFileFromDataset) {
  const auto spec = parse_hdf5_spec("run/a.h5:/group/desc");
  ASSERT_TRUE(spec.has_value());
  EXPECT_EQ(spec->file, "run/a.h5");
  EXPECT_EQ(spec->dataset, "/group/desc");
  EXPECT_EQ(hdf5_spec_text(*spec), "run/a.h5:/group/desc");

  const auto colon_in_dataset = parse_hdf5_spec("a.HDF5:/x:y");
  ASSERT_TRUE(colon_in_dataset.has_value());
  EXPECT_EQ(colon_in_dataset->file, "a.HDF5");
  EXPECT_EQ(colon_in_dataset->dataset, "/x:y");

  const auto colon_in_folder = parse_hdf5_spec("c:old/b.he5:desc");
  ASSERT_TRUE(colon_in_folder.has_value());
  EXPECT_EQ(colon_in_folder->file, "c:old/b.he5");
  EXPECT_EQ(colon_in_folder->dataset, "desc");
}

TEST(Hdf5SpecTest, FileOnly) {
  for (const std::string text : {"a.h5", "a.hdf5", "dir/A.H5", "x.He5", "a.h5:"}) {
    const auto spec = parse_hdf5_spec(text);
    ASSERT_TRUE(spec.has_value()) << text;
    EXPECT_EQ(spec->file, text.back() == ':' ? text.substr(0, text.size() - 1) : text);
    EXPECT_EQ(spec->dataset, "");
  }
}

TEST(Hdf5SpecTest, OtherFilesAreNotHdf5) {
  for (const std::string text : {"a.npy", "a.csv", "a.h5x", "h5", "a.hdf", "a.npy:/desc", ""}) {
    EXPECT_FALSE(parse_hdf5_spec(text).has_value()) << text;
  }
}

TEST_F(Hdf5FileTest, Float32RoundTripInNestedGroup) {
  Matrix<float> m(2, 3);
  m.values = {1.5f, -2.0f, 1e-30f, std::numeric_limits<float>::max(), 0.0f, 1.0f / 3.0f};
  const Hdf5Spec spec{path("a.h5"), "/g/sub/desc"};
  write_hdf5(spec, m);
  int rank = 0;
  const Matrix<float> back = read_hdf5_float32(spec, &rank);
  EXPECT_EQ(rank, 2);
  EXPECT_EQ(back.rows, 2);
  EXPECT_EQ(back.cols, 3);
  EXPECT_EQ(back.values, m.values);
  EXPECT_EQ(files_in_dir(), 1u);
}

// write_hdf5 of `m` to `spec`, then `read` of `spec`, gives back `m`: its shape and exact values.
template <typename T>
void expect_round_trip(const Hdf5Spec& spec, const Matrix<T>& m, Matrix<T> (*read)(const Hdf5Spec&, int*)) {
  write_hdf5(spec, m);
  const Matrix<T> back = read(spec, nullptr);
  EXPECT_EQ(back.rows, m.rows);
  EXPECT_EQ(back.cols, m.cols);
  EXPECT_EQ(back.values, m.values);
}

TEST_F(Hdf5FileTest, Float64RoundTrip) {
  Matrix<double> m(3, 2);
  m.values = {0.1, -1e300, 5e-324, 2.0, 3.0, 123456789.123456789};
  expect_round_trip({path("d.hdf5"), "pos"}, m, read_hdf5_float64);
}

TEST_F(Hdf5FileTest, Int64RoundTrip) {
  Matrix<int64_t> m(2, 2);
  m.values = {0, 10, std::numeric_limits<int64_t>::min(), (int64_t{1} << 62) + 3};
  expect_round_trip({path("b.h5"), "/bounds"}, m, read_hdf5_int64);
}

TEST_F(Hdf5FileTest, EmptyDatasetNameWritesDataAndReadsTheOnlyDataset) {
  Matrix<float> m(1, 2);
  m.values = {4.0f, 5.0f};
  write_hdf5({path("a.h5"), ""}, m);
  EXPECT_EQ(read_hdf5_float32({path("a.h5"), "/data"}).values, m.values);
  EXPECT_EQ(read_hdf5_float32({path("a.h5"), ""}).values, m.values);

  const std::vector<float> other = {7, 8, 9};
  add_dataset(path("n.h5"), "/deep/inside/x", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {3}, other.data());
  EXPECT_EQ(read_hdf5_float32({path("n.h5"), ""}).values, other);
}

TEST_F(Hdf5FileTest, SeveralDatasetsNeedAName) {
  const std::vector<float> v = {1, 2};
  add_dataset(path("m.h5"), "/a", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2}, v.data());
  add_dataset(path("m.h5"), "/g/b", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2}, v.data());
  const std::string message = error_of([&] { read_hdf5_float32({path("m.h5"), ""}); });
  EXPECT_TRUE(contains(message, "m.h5: holds 2 datasets (/a, /g/b)"));
  EXPECT_TRUE(contains(message, "m.h5:/a"));
}

TEST_F(Hdf5FileTest, MissingDatasetListsWhatExists) {
  write_hdf5({path("x.h5"), "/g/desc"}, Matrix<float>(1, 1, 1.0f));
  const std::string message = error_of([&] { read_hdf5_float32({path("x.h5"), "/desc"}); });
  EXPECT_TRUE(contains(message, "x.h5:/desc: no such dataset"));
  EXPECT_TRUE(contains(message, "the file holds: /g/desc"));
  EXPECT_TRUE(contains(error_of([&] { read_hdf5_float32({path("x.h5"), "/nope/deeper/desc"}); }), "no such dataset"));
}

TEST_F(Hdf5FileTest, GroupIsNotADataset) {
  write_hdf5({path("x.h5"), "/g/desc"}, Matrix<float>(1, 1, 1.0f));
  const std::string message = error_of([&] { read_hdf5_float64({path("x.h5"), "/g"}); });
  EXPECT_TRUE(contains(message, "x.h5:/g: is a group, not a dataset"));
}

TEST_F(Hdf5FileTest, FileWithoutDatasets) {
  write_hdf5({path("e.h5"), "/g/desc"}, Matrix<float>(1, 1, 1.0f));
  add_group(path("e.h5"), "/empty");
  const hid_t f = H5Fopen(path("e.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(H5Ldelete(f, "/g", H5P_DEFAULT), 0);
  H5Fclose(f);
  EXPECT_TRUE(contains(error_of([&] { read_hdf5_float32({path("e.h5"), ""}); }), "e.h5: holds no datasets"));
}

TEST_F(Hdf5FileTest, IntegerDatasetIsNotFloat32) {
  const std::vector<int32_t> v = {1, 2, 3, 4};
  add_dataset(path("i.h5"), "/desc", H5T_STD_I32LE, H5T_NATIVE_INT32, {2, 2}, v.data());
  const std::string message = error_of([&] { read_hdf5_float32({path("i.h5"), "/desc"}); });
  EXPECT_TRUE(contains(message, "i.h5:/desc: expected a floating-point dataset, found a 32-bit signed integer dataset"));
  EXPECT_EQ(read_hdf5_float64({path("i.h5"), "/desc"}).values, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(read_hdf5_int64({path("i.h5"), "/desc"}).values, (std::vector<int64_t>{1, 2, 3, 4}));
}

TEST_F(Hdf5FileTest, UnsignedIntegers) {
  const std::vector<uint16_t> small = {0, 65535};
  add_dataset(path("u.h5"), "/small", H5T_STD_U16LE, H5T_NATIVE_UINT16, {2}, small.data());
  const std::vector<uint64_t> big = {1, ~uint64_t{0}};
  add_dataset(path("u.h5"), "/big", H5T_STD_U64LE, H5T_NATIVE_UINT64, {1, 2}, big.data());
  EXPECT_EQ(read_hdf5_int64({path("u.h5"), "/small"}).values, (std::vector<int64_t>{0, 65535}));
  const std::string message = error_of([&] { read_hdf5_int64({path("u.h5"), "/big"}); });
  EXPECT_TRUE(contains(message, "u.h5:/big: element (0, 1) is 18446744073709551615, outside the int64 range"));
}

TEST_F(Hdf5FileTest, Int64FromFloats) {
  const std::vector<double> whole = {0, -3, 1e12};
  add_dataset(path("f.h5"), "/whole", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, whole.data());
  const std::vector<double> half = {0, 1.5};
  add_dataset(path("f.h5"), "/half", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {1, 2}, half.data());
  EXPECT_EQ(read_hdf5_int64({path("f.h5"), "/whole"}).values, (std::vector<int64_t>{0, -3, 1000000000000}));
  const std::string message = error_of([&] { read_hdf5_int64({path("f.h5"), "/half"}); });
  EXPECT_TRUE(contains(message, "f.h5:/half: element (0, 1) is 1.5, expected an integer"));
}

TEST_F(Hdf5FileTest, Float64DatasetReadAsFloat32) {
  const std::vector<double> v = {0.5, 1e-3, -2e38};
  add_dataset(path("d.h5"), "/v", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, v.data());
  const Matrix<float> m = read_hdf5_float32({path("d.h5"), "/v"});
  EXPECT_EQ(m.values, (std::vector<float>{0.5f, static_cast<float>(1e-3), -2e38f}));

  const std::vector<double> big = {1.0, 1e300};
  add_dataset(path("d.h5"), "/big", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {2}, big.data());
  const std::string message = error_of([&] { read_hdf5_float32({path("d.h5"), "/big"}); });
  EXPECT_TRUE(contains(message, "d.h5:/big: element 1 is 1e+300, outside the float32 range"));
}

TEST_F(Hdf5FileTest, OneDimensionalBecomesAColumn) {
  const std::vector<float> v = {1, 2, 3};
  add_dataset(path("v.h5"), "/v", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {3}, v.data());
  int rank = 0;
  const Matrix<double> m = read_hdf5_float64({path("v.h5"), "/v"}, &rank);
  EXPECT_EQ(rank, 1);
  EXPECT_EQ(m.rows, 3);
  EXPECT_EQ(m.cols, 1);
  EXPECT_EQ(m.values, (std::vector<double>{1, 2, 3}));
}

TEST_F(Hdf5FileTest, ThreeDimensionalIsRejected) {
  const std::vector<float> v(24, 0.0f);
  add_dataset(path("c.h5"), "/desc", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2, 3, 4}, v.data());
  const std::string message = error_of([&] { read_hdf5_float32({path("c.h5"), "/desc"}); });
  EXPECT_TRUE(contains(message, "c.h5:/desc: expected a 1-D or 2-D dataset, found 3-D [2, 3, 4]"));
}

TEST_F(Hdf5FileTest, StringDatasetIsRejected) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 4);
  add_dataset(path("s.h5"), "/names", type, type, {2}, "abcdefgh");
  H5Tclose(type);
  const std::string message = error_of([&] { read_hdf5_float64({path("s.h5"), "/names"}); });
  EXPECT_TRUE(contains(message, "s.h5:/names: expected a floating-point or integer dataset, found a string dataset"));
}

TEST_F(Hdf5FileTest, MissingFile) {
  const std::string message = error_of([&] { read_hdf5_float32({path("nope.h5"), "/desc"}); });
  EXPECT_TRUE(contains(message, "nope.h5:/desc: file not found"));
}

TEST_F(Hdf5FileTest, NotAnHdf5File) {
  std::ofstream(path("fake.h5")) << "just text\n";
  const std::string message = error_of([&] { read_hdf5_float32({path("fake.h5"), ""}); });
  EXPECT_TRUE(contains(message, "fake.h5: not an HDF5 file"));
}

TEST_F(Hdf5FileTest, TruncatedFile) {
  Matrix<double> m(100, 100, 1.0);
  write_hdf5({path("t.h5"), "/d"}, m);
  fs::resize_file(path("t.h5"), 4000);
  const std::string message = error_of([&] { read_hdf5_float64({path("t.h5"), "/d"}); });
  EXPECT_TRUE(contains(message, "t.h5"));
  EXPECT_TRUE(contains(message, "truncated"));
}

TEST_F(Hdf5FileTest, WriteIntoMissingFolderLeavesNothingBehind) {
  const Hdf5Spec spec{path("missing/out.h5"), "/desc"};
  const std::string message = error_of([&] { write_hdf5(spec, Matrix<float>(2, 2, 1.0f)); });
  EXPECT_TRUE(contains(message, "missing/out.h5:/desc: cannot write"));
  EXPECT_TRUE(contains(message, "does not exist"));
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(Hdf5FileTest, FailedWriteKeepsTheOldFileAndRemovesTheTemporary) {
  Matrix<double> old_values(1, 2);
  old_values.values = {1.0, 2.0};
  write_hdf5({path("keep.h5"), "/d"}, old_values);
  const std::string message = error_of([&] { write_hdf5({path("keep.h5"), "/"}, Matrix<double>(3, 3, 9.0)); });
  EXPECT_TRUE(contains(message, "keep.h5:/: cannot create dataset '/'"));
  EXPECT_EQ(files_in_dir(), 1u);
  EXPECT_EQ(read_hdf5_float64({path("keep.h5"), "/d"}).values, old_values.values);
}

}  // namespace
}  // namespace seqmatchnet
