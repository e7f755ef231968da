#include "seqmatchnet/data/io/tensor_io.h"

#include <new>
#include <stdexcept>

namespace seqmatchnet {

torch::Tensor read_descriptor_tensor(const std::string& spec, DescriptorStats* stats) {
  torch::Tensor t;
  read_descriptor_matrix_into(
      spec,
      [&t](int64_t rows, int64_t cols) {
        try {
          t = torch::empty({rows, cols}, torch::kFloat32);
        } catch (const c10::Error&) {
          throw std::bad_alloc();  // the reader's "not enough memory to load ..." error
        }
        return t.data_ptr<float>();
      },
      stats);
  return t;
}

namespace {

template <typename T>
MatrixView<T> view_of(const torch::Tensor& t) {
  return MatrixView<T>(t.size(0), t.size(1), t.data_ptr<T>());
}

}  // namespace

void write_tensor(const std::string& spec, const torch::Tensor& t) {
  if (t.dim() != 2) throw std::logic_error("write_tensor: expected a 2-D tensor, got " + std::to_string(t.dim()) + "-D");
  const torch::Tensor c = t.to(torch::kCPU).contiguous();  // no copy when it already is
  switch (c.scalar_type()) {
    case torch::kFloat32: return write_matrix(spec, view_of<float>(c));
    case torch::kFloat64: return write_matrix(spec, view_of<double>(c));
    case torch::kInt64: return write_matrix(spec, view_of<int64_t>(c));
    default: break;
  }
  throw std::logic_error(std::string("write_tensor: expected float32, float64 or int64, got ") +
                         c10::toString(c.scalar_type()));
}

}  // namespace seqmatchnet
