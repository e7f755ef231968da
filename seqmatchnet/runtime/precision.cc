#include "seqmatchnet/runtime/precision.h"

#include <fstream>
#include <mutex>
#include <sstream>

#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/runtime/onednn_matmul.h"

namespace seqmatchnet {

namespace {

thread_local Precision current = Precision::kFp32;

bool has_word(const std::string& text, const std::string& word) {
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool starts = at == 0 || text[at - 1] == ' ' || text[at - 1] == '\t' || text[at - 1] == ':';
    const size_t end = at + word.size();
    const bool ends = end == text.size() || text[end] == ' ' || text[end] == '\n' || text[end] == '\t';
    if (starts && ends) return true;
  }
  return false;
}

}  // namespace

std::string CpuBf16Features::flags() const {
  std::string s = std::string(avx512_bf16 ? "avx512_bf16" : "") + (avx512_bf16 && amx_bf16 ? " " : "") +
                  (amx_bf16 ? "amx_bf16" : "");
  return s.empty() ? "none" : s;
}

CpuBf16Features cpu_bf16_features_from(const std::string& cpuinfo) {
  // The first processor's flags line (all cores of a machine report the same).
  std::string flags = cpuinfo;
  const size_t at = cpuinfo.find("flags");
  if (at != std::string::npos) flags = cpuinfo.substr(at, cpuinfo.find('\n', at) - at);
  CpuBf16Features f;
  f.avx512_bf16 = has_word(flags, "avx512_bf16");
  f.amx_bf16 = has_word(flags, "amx_bf16");
  return f;
}

const CpuBf16Features& cpu_bf16_features() {
  static const CpuBf16Features features = [] {
    std::ifstream in("/proc/cpuinfo");
    std::ostringstream s;
    s << in.rdbuf();
    return cpu_bf16_features_from(s.str());
  }();
  return features;
}

Precision resolve_precision(Precision requested, const torch::Device& device, const CpuBf16Features& cpu) {
  if (requested == Precision::kBf16 && device.is_cpu() && !cpu.native()) {
    // Asked for by name where it is emulated: it works, but a user should know why it crawls.
    static std::once_flag once;
    std::call_once(once, [] {
      spdlog::warn("precision bf16 on a CPU without bf16 instructions (no avx512_bf16 or amx_bf16): its products are "
                   "emulated, some 55x slower than fp32 (measured on a Zen 1 EPYC); auto picks fp32 here");
    });
  }
  if (requested != Precision::kAuto) return requested;
  if (device.is_cuda()) return Precision::kBf16;
  return cpu.native() ? Precision::kBf16 : Precision::kFp32;
}

Precision product_precision() { return current; }

ProductPrecisionScope::ProductPrecisionScope(Precision resolved) : previous_(current) {
  if (resolved == Precision::kAuto) throw std::logic_error("ProductPrecisionScope: resolve auto first");
  current = resolved;
}

ProductPrecisionScope::~ProductPrecisionScope() { current = previous_; }

bool bf16_product_keeps_float32() { return onednn_bf16_matmul_available(); }

std::optional<OnednnOperands> onednn_product_operands(const torch::Tensor& a, const torch::Tensor& b_rows) {
  const bool bf16 = current == Precision::kBf16;
  const auto fits = [](const torch::Tensor& t) {
    return t.dim() == 2 && t.device().is_cpu() && !t.requires_grad() && t.scalar_type() == torch::kFloat32;
  };
  if (!fits(a) || !fits(b_rows)) return std::nullopt;
  if (bf16 && onednn_bf16_matmul_available()) return OnednnOperands::kBf16;
  if (!bf16 && onednn_fp32_matmul_preferred()) return OnednnOperands::kFp32;
  return std::nullopt;
}

std::string precision_description(Precision resolved, const torch::Device& device) {
  if (resolved != Precision::kBf16) return choice_name(resolved);
  return device.is_cpu() && bf16_product_keeps_float32() ? "bf16 (float32 results through oneDNN)"
                                                          : "bf16 (results rounded to bf16)";
}

torch::Tensor product(const torch::Tensor& a, const torch::Tensor& b) {
  if (const auto operands = onednn_product_operands(a, b.t())) {
    return onednn_matmul_nt(a, b.t(), *operands);  // float32 out: in bf16 only the operands are rounded
  }
  if (current != Precision::kBf16 || a.scalar_type() != torch::kFloat32) return torch::matmul(a, b);
  return torch::matmul(a.to(torch::kBFloat16), b.to(torch::kBFloat16)).to(torch::kFloat32);
}

}  // namespace seqmatchnet
