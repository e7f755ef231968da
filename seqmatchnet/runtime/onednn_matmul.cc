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
  if (epilogue != OnednnEpilogue::kNone) {
    const float shift = epilogue == OnednnEpilogue::kUnitDistance ? 2.f : 0.f;
    ops.append_eltwise(1.f, dnnl::algorithm::eltwise_linear, -2.f, shift);  // 2 - 2 dot, or -2 x
    ops.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);       // max(0, .)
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

// Where oneDNN has no fast kernel it falls back to reference code, whose names start with "ref".
bool fast_kernel(OnednnOperands operands, const char* kernel_prefix) {
  try {
    const dnnl::matmul::primitive_desc pd = describe_matmul(64, 64, 64, operands, OnednnEpilogue::kUnitDistance);
    const std::string kernel = pd.impl_info_str();
    return kernel.rfind("ref", 0) != 0 && kernel.rfind(kernel_prefix, 0) == 0;
  } catch (const dnnl::error&) {
    return false;  // oneDNN 2.6 on a CPU without AVX-512: no bf16 matmul at all
  }
}

}  // namespace onednn_detail

bool onednn_bf16_matmul_available() {
  static const bool available = onednn_detail::fast_kernel(OnednnOperands::kBf16, "");
  return available;
}

bool onednn_fp32_matmul_preferred() {
  static const bool preferred = onednn_detail::fast_kernel(OnednnOperands::kFp32, "brg:avx512");
  return preferred;
}

torch::Tensor onednn_round_to_bf16(const torch::Tensor& t) {
  if (!t.device().is_cpu() || t.scalar_type() != torch::kFloat32) {
    throw std::invalid_argument("onednn_round_to_bf16: expected a float32 CPU tensor");
  }
  const torch::Tensor from = t.contiguous();
  torch::Tensor to = torch::empty(from.sizes(), from.options().dtype(torch::kBFloat16));
  if (from.numel() == 0) return to;
  // As one row of numel() elements: a reorder between two plain layouts of the same shape.
  const dnnl::memory::dims shape{1, from.numel()};
  dnnl::engine& engine = onednn_detail::onednn_cpu_engine();
  dnnl::memory source({shape, dnnl::memory::data_type::f32, dnnl::memory::format_tag::ab}, engine, from.data_ptr());
  dnnl::memory target({shape, dnnl::memory::data_type::bf16, dnnl::memory::format_tag::ab}, engine, to.data_ptr());
  dnnl::stream stream(engine);
  dnnl::reorder(source, target).execute(stream, source, target);
  stream.wait();
  return to;
}

void onednn_matmul_nt_into(const torch::Tensor& a, const torch::Tensor& b_rows, torch::Tensor& out,
                           OnednnOperands operands, OnednnEpilogue epilogue) {
  if (a.dim() != 2 || b_rows.dim() != 2 || a.size(1) != b_rows.size(1)) {
    throw std::invalid_argument("onednn_matmul_nt: expected [n, k] and [m, k] with one k, got " + std::to_string(a.dim()) +
                                "-D and " + std::to_string(b_rows.dim()) + "-D tensors");
  }
  const auto accepted = [operands](const torch::Tensor& t) {
    return t.device().is_cpu() && (t.scalar_type() == torch::kFloat32 ||
                                   (operands == OnednnOperands::kBf16 && t.scalar_type() == torch::kBFloat16));
  };
  if (!accepted(a) || !accepted(b_rows)) {
    throw std::invalid_argument(operands == OnednnOperands::kBf16
                                    ? "onednn_matmul_nt: expected float32 or bfloat16 CPU tensors"
                                    : "onednn_matmul_nt: expected float32 CPU tensors");
  }
  const int64_t n = a.size(0), k = a.size(1), m = b_rows.size(0);
  if (!out.device().is_cpu() || out.scalar_type() != torch::kFloat32 || !out.is_contiguous() ||
      out.sizes() != torch::IntArrayRef({n, m})) {
    throw std::invalid_argument("onednn_matmul_nt_into: expected a contiguous float32 CPU output of [" +
                                std::to_string(n) + ", " + std::to_string(m) + "]");
  }
  if (n == 0 || m == 0) return;
  if (k == 0) {  // oneDNN refuses empty reductions: the product of nothing is 0
    out.fill_(epilogue == OnednnEpilogue::kUnitDistance ? std::sqrt(2.0) : 0.0);  // sqrt(-2 x 0) = 0
    return;
  }
  const auto operand = [operands](const torch::Tensor& t) {
    return operands == OnednnOperands::kBf16 && t.scalar_type() == torch::kFloat32 ? onednn_round_to_bf16(t)
                                                                                  : t.contiguous();
  };
  const torch::Tensor source = operand(a), weights = operand(b_rows);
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
}

torch::Tensor onednn_matmul_nt(const torch::Tensor& a, const torch::Tensor& b_rows, OnednnOperands operands,
                               OnednnEpilogue epilogue) {
  torch::Tensor out = torch::empty({a.dim() == 2 ? a.size(0) : 0, b_rows.dim() == 2 ? b_rows.size(0) : 0},
                                   a.options().dtype(torch::kFloat32));
  onednn_matmul_nt_into(a, b_rows, out, operands, epilogue);
  return out;
}

}  // namespace seqmatchnet
