// Descriptor files straight into tensors, tensors straight into files (data/io/tensor_io.h): the
// same values and errors as the Matrix readers and writers they bypass.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/traversal.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace tensor_io_test {

using test::contains;
using test::error_of;

class TensorIoTest : public test::TempFolderTest {
 protected:
  TensorIoTest() : TempFolderTest("seqmatchnet_tensor_io_") {}
};

using test::write_raw_npy;

std::vector<float> values_of(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

TEST_F(TensorIoTest, DescriptorTensorHoldsWhatTheMatrixReaderReads) {
  // float32 C order (read in one piece), float64 Fortran order (converted), HDF5 (copied).
  const std::vector<float> row_major = {0.5f, -1, 0, 0, 2, 3};
  write_raw_npy(path("c.npy"), "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", test::raw_bytes_of(row_major));
  write_raw_npy(path("f.npy"), "{'descr': '<f8', 'fortran_order': True, 'shape': (3, 2), }",
                test::raw_bytes_of(std::vector<double>{0.5, 0, 2, -1, 0, 3}));
  Matrix<float> m(3, 2);
  m.values = row_major;
  write_matrix(path("d.h5") + ":/desc", m);
  for (const std::string& spec : {path("c.npy"), path("f.npy"), path("d.h5") + ":/desc"}) {
    DescriptorStats stats;
    const torch::Tensor t = read_descriptor_tensor(spec, &stats);
    EXPECT_EQ(t.scalar_type(), torch::kFloat32) << spec;
    EXPECT_EQ(t.sizes(), (torch::IntArrayRef{3, 2})) << spec;
    EXPECT_EQ(values_of(t), read_descriptor_matrix(spec).values) << spec;
    EXPECT_EQ(values_of(t), row_major) << spec;
    EXPECT_EQ(stats.zero_rows, 1) << spec;
  }
}

TEST_F(TensorIoTest, BadDescriptorFilesGiveTheOneLineErrors) {
  write_raw_npy(path("t.npy"), "{'descr': '<f4', 'fortran_order': False, 'shape': (8000, 4096), }",
                std::string(100, '\0'));
  const std::string truncated = error_of([&] { read_descriptor_tensor(path("t.npy")); });
  EXPECT_TRUE(contains(truncated, path("t.npy") + ": truncated: header says [8000, 4096] float32")) << truncated;
  EXPECT_EQ(truncated.find('\n'), std::string::npos) << truncated;
  write_raw_npy(path("b.npy"), "{'descr': '>f4', 'fortran_order': False, 'shape': (1, 1), }", std::string(4, '\0'));
  EXPECT_TRUE(contains(error_of([&] { read_descriptor_tensor(path("b.npy")); }), "big-endian dtype '>f4'"));
  EXPECT_TRUE(contains(error_of([&] { read_descriptor_tensor(path("gone.npy")); }), "gone.npy: file not found"));
}

TEST_F(TensorIoTest, WriteTensorWritesTheLogicalValuesOfAnyLayout) {
  const torch::Tensor t = torch::arange(12, torch::kFloat32).view({3, 4});
  write_tensor(path("c.npy"), t);
  write_tensor(path("t.npy"), t.t());  // not contiguous: written as the [4, 3] matrix it shows
  const Matrix<float> c = read_npy_float32(path("c.npy"));
  EXPECT_EQ(c.rows, 3);
  EXPECT_EQ(c.values, values_of(t));
  const Matrix<float> transposed = read_npy_float32(path("t.npy"));
  EXPECT_EQ(transposed.rows, 4);
  EXPECT_EQ(transposed.values, values_of(t.t()));

  write_tensor(path("i.npy"), torch::tensor({int64_t{-3}, int64_t{1} << 40}).view({1, 2}));
  EXPECT_EQ(read_npy_int64(path("i.npy")).values, (std::vector<int64_t>{-3, int64_t{1} << 40}));
  write_tensor(path("d.h5") + ":/x", torch::tensor({0.1, 0.2}, torch::kFloat64).view({2, 1}));
  EXPECT_EQ(read_position_matrix(path("d.h5") + ":/x").values, (std::vector<double>{0.1, 0.2}));
}

TEST_F(TensorIoTest, WriteTensorRefusesWhatNoFileTypeHolds) {
  EXPECT_THROW(write_tensor(path("v.npy"), torch::zeros({3})), std::logic_error);
  EXPECT_THROW(write_tensor(path("i.npy"), torch::zeros({2, 2}, torch::kInt32)), std::logic_error);
  EXPECT_TRUE(contains(error_of([&] { write_tensor(path("x.csv"), torch::zeros({2, 2})); }), "cannot write this file type"));
}

TEST_F(TensorIoTest, TraversalKeepsTheTensorItWasGiven) {
  const torch::Tensor descriptors = torch::randn({4, 3});
  Matrix<double> positions(4, 1);
  const Traversal t = make_traversal("t", descriptors, positions, {});
  EXPECT_EQ(t.descriptors.data_ptr(), descriptors.data_ptr());  // no copy
  EXPECT_EQ(t.seq_bounds.size(0), 4);
  EXPECT_TRUE(contains(error_of([&] { make_traversal("t", descriptors, Matrix<double>(3, 1), {}); }),
                       "t: positions have 3 rows, descriptors 4"));
}

}  // namespace tensor_io_test
}  // namespace seqmatchnet
