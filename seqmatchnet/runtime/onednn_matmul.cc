#include "seqmatchnet/runtime/onednn_matmul.h"

#include <oneapi/dnnl/dnnl.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace seqmatchnet {

// Named, not anonymous: this file shares a unity batch with others (their helpers must not clash).
namespace onednn_detail {

dnnl::engine& onednn_cpu_engine() {
  static dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  return engine;
}

dnnl::primitive_attr epilogue_attributes(OnednnEpilogue epilogue) {
  dnnl::post_ops ops;
  if (epilogue == OnednnEpilogue::kUnitDistance) {
    ops.append_eltwise(1.f, dnnl::algorithm::eltwise_linear, -2.f, 2.f);  // 2 - 2 dot
    ops.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);     // max(0, .)
    ops.append_eltwise(1.f, dnnl::algorithm::eltwise_sqrt, 0.f, 0.f);
  }
  dnnl::primitive_attr attr;
  attr.set_post_ops(ops);
  return attr;
}

// The matmul of [n, k] row-major source and [k, m] weights stored as [m, k] row-major (format
// ba: the query descriptors as they are), into [n, m] row-major float32.
dnnl::matmul::primitive_desc describe_matmul(int64_t n, int64_t k, int64_t m, OnednnOperands operands,
                                      OnednnEpilogue epilogue) {
  const dnnl::memory::data_type type = operands == OnednnOperands::kBf16 ? dnnl::memory::data_type::bf16 : dnnl::memory::data_type::f32;
  const dnnl::memory::desc source({n, k}, type, dnnl::memory::format_tag::ab);
  const dnnl::memory::desc weights({k, m}, type, dnnl::memory::format_tag::ba);
  const dnnl::memory::desc destination({n, m}, dnnl::memory::data_type::f32, dnnl::memory::format_tag::ab);
  return dnnl::matmul::primitive_desc(dnnl::matmul::desc(source, weights, destination), epilogue_attributes(epilogue),
                                      onednn_cpu_engine());
}

}  // namespace onednn_detail

bool onednn_bf16_matmul_available() {
  static const bool available = [] {
    try {
      const dnnl::matmul::primitive_desc pd = onednn_detail::describe_matmul(64, 64, 64, OnednnOperands::kBf16, OnednnEpilogue::kUnitDistance);
      return std::string(pd.impl_info_str()).rfind("ref", 0) != 0;
    } catch (const dnnl::error&) {
      return false;  // oneDNN 2.6 on a CPU without AVX-512: no bf16 matmul at all
    }
  }();
  return available;
}

torch::Tensor onednn_matmul_nt(const torch::Tensor& a, const torch::Tensor& b_rows, OnednnOperands operands,
                               OnednnEpilogue epilogue) {
  if (a.dim() != 2 || b_rows.dim() != 2 || a.size(1) != b_rows.size(1)) {
    throw std::invalid_argument("onednn_matmul_nt: expected [n, k] and [m, k] with one k, got " + std::to_string(a.dim()) +
                                "-D and " + std::to_string(b_rows.dim()) + "-D tensors");
  }
  if (!a.device().is_cpu() || !b_rows.device().is_cpu() || a.scalar_type() != torch::kFloat32 ||
      b_rows.scalar_type() != torch::kFloat32) {
    throw std::invalid_argument("onednn_matmul_nt: expected float32 CPU tensors");
  }
  const int64_t n = a.size(0), k = a.size(1), m = b_rows.size(0);
  torch::Tensor out = torch::empty({n, m}, a.options());
  if (n == 0 || m == 0) return out;
  if (k == 0) {  // oneDNN refuses empty reductions: the product of nothing is 0
    out.zero_();
    return epilogue == OnednnEpilogue::kUnitDistance ? out.fill_(std::sqrt(2.0)) : out;
  }
  const auto type = operands == OnednnOperands::kBf16 ? torch::kBFloat16 : torch::kFloat32;
  const torch::Tensor source = a.to(type).contiguous(), weights = b_rows.to(type).contiguous();
  dnnl::matmul::primitive_desc pd;
  try {
    pd = onednn_detail::describe_matmul(n, k, m, operands, epilogue);
  } catch (const dnnl::error& e) {
    throw std::runtime_error(std::string("oneDNN has no matmul for these operands on this CPU: ") + e.what());
  }
  const dnnl::matmul product(pd);  // oneDNN's primitive cache makes a repeated shape cheap
  dnnl::memory source_memory(pd.src_desc(), onednn_detail::onednn_cpu_engine(), source.data_ptr());
  dnnl::memory weights_memory(pd.weights_desc(), onednn_detail::onednn_cpu_engine(), weights.data_ptr());
  dnnl::memory out_memory(pd.dst_desc(), onednn_detail::onednn_cpu_engine(), out.data_ptr());
  dnnl::stream stream(onednn_detail::onednn_cpu_engine());
  product.execute(stream, {{DNNL_ARG_SRC, source_memory}, {DNNL_ARG_WEIGHTS, weights_memory}, {DNNL_ARG_DST, out_memory}});
  stream.wait();
  return out;
}

}  // namespace seqmatchnet
