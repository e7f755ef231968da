#include "seqmatchnet/model/export.h"

#include <torch/script.h>

#include <filesystem>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

// TorchScript source of the exported module. Only aten builtins, so it compiles without Python.
constexpr const char* kModuleSource = R"JIT(
def forward(self, x: Tensor) -> Tensor:
    y = torch.matmul(x, self.weight.t()) + self.bias
    norm = torch.linalg_vector_norm(y, 2.0, [-1], True)
    return y / torch.clamp_min(norm, 1e-12)

def window_starts(self, n: int) -> Tensor:
    half = self.seq_len // 2
    starts = torch.arange(n) - half
    return torch.clamp(starts, 0, n - self.seq_len)

def match(self, reference: Tensor, query: Tensor) -> Tensor:
    n = reference.size(0)
    m = query.size(0)
    assert n >= self.seq_len and m >= self.seq_len, "match: reference and query need at least seq_len frames each"
    r = self.forward(reference)
    q = self.forward(query)
    single = torch.sqrt(torch.clamp_min(2.0 - 2.0 * torch.matmul(r, q.t()), 0.0))
    kernel = torch.eye(self.seq_len, dtype=single.dtype, device=single.device) / float(self.seq_len)
    valid = torch.conv2d(single.unsqueeze(0).unsqueeze(0), kernel.unsqueeze(0).unsqueeze(0))[0, 0]
    rows = self.window_starts(n).to(single.device)
    cols = self.window_starts(m).to(single.device)
    return valid.index_select(0, rows).index_select(1, cols)
)JIT";

}  // namespace

void export_torchscript(SeqMatchTransform model, int64_t seq_len, const std::string& path) {
  model->to(torch::kCPU);
  torch::jit::Module module("SeqMatchNetTransform");
  module.register_parameter("weight", model->linear()->weight.detach().clone(), /*is_buffer=*/false);
  module.register_parameter("bias", model->linear()->bias.detach().clone(), /*is_buffer=*/false);
  module.register_attribute("seq_len", c10::IntType::get(), seq_len);
  module.register_attribute("in_dim", c10::IntType::get(), model->in_dim());
  module.register_attribute("out_dim", c10::IntType::get(), model->out_dim());
  module.define(kModuleSource);
  module.eval();
  // Through a stream, as save_checkpoint does: LibTorch cannot fail a write without terminating.
  write_stream_atomically(path, [&](std::ostream& out) { module.save(out); });
}

}  // namespace seqmatchnet

namespace seqmatchnet {

struct TorchScriptTransform::Impl {
  mutable torch::jit::Module module;
  int64_t seq_len = 0;
  int64_t in_dim = 0;
};

TorchScriptTransform::TorchScriptTransform(const std::string& path) : impl_(std::make_unique<Impl>()) {
  if (!std::filesystem::is_regular_file(path)) throw UserError(path + ": TorchScript model not found");
  try {
    impl_->module = torch::jit::load(path, torch::kCPU);
    impl_->seq_len = impl_->module.attr("seq_len").toInt();
    impl_->in_dim = impl_->module.attr("in_dim").toInt();
  } catch (const c10::Error&) {
    throw UserError(path + ": not a seqmatchnet TorchScript export (expected a file written by `seqmatchnet export`)");
  }
  impl_->module.eval();
}

TorchScriptTransform::~TorchScriptTransform() = default;
TorchScriptTransform::TorchScriptTransform(TorchScriptTransform&&) noexcept = default;

torch::Tensor TorchScriptTransform::embed(const torch::Tensor& descriptors) const {
  return map_row_chunks(descriptors, 8192,
                        [&](const torch::Tensor& rows) { return impl_->module.forward({rows}).toTensor(); });
}

torch::Tensor TorchScriptTransform::match(const torch::Tensor& reference, const torch::Tensor& query) const {
  const torch::NoGradGuard no_grad;
  return impl_->module.get_method("match")({reference, query}).toTensor();
}

int64_t TorchScriptTransform::seq_len() const { return impl_->seq_len; }
int64_t TorchScriptTransform::in_dim() const { return impl_->in_dim; }

}  // namespace seqmatchnet
