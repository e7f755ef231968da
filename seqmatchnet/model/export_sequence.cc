#include "seqmatchnet/model/export_sequence.h"

#include <torch/script.h>

#include "seqmatchnet/model/export_metadata.h"
#include "seqmatchnet/model/export_online.h"

namespace seqmatchnet {

namespace {

// The L2 normalisation of every export (export.cc's forward), as a helper method.
constexpr const char* kNormalise = R"JIT(
def normalise(self, y: Tensor) -> Tensor:
    norm = torch.linalg_vector_norm(y, 2.0, [-1], True)
    return y / torch.clamp_min(norm, 1e-12)

def shape_checksum(self) -> str:
    return "shape:" + str(self.in_dim) + ":" + str(self.out_dim) + ":" + str(self.seq_len) + ":" + str(self.kernel_size) + ":" + self.kind + ";"
)JIT";

constexpr const char* kSmoothing = R"JIT(
def forward(self, x: Tensor) -> Tensor:
    return self.normalise(torch.mean(x, 1))

def compute_checksum(self) -> str:
    return self.shape_checksum()
)JIT";

// w_t = -1/(L/2) for t < floor(L/2), +1/(L/2) otherwise, as the release's Delta.
constexpr const char* kDelta = R"JIT(
def forward(self, x: Tensor) -> Tensor:
    length = x.size(1)
    sign = (torch.arange(length, device=x.device) >= length // 2).to(x.dtype) * 2.0 - 1.0
    w = sign / (length / 2.0)
    return self.normalise(torch.matmul(x.permute(0, 2, 1), w))

def compute_checksum(self) -> str:
    return self.shape_checksum()
)JIT";

constexpr const char* kSeqNet = R"JIT(
def forward(self, x: Tensor) -> Tensor:
    assert x.size(1) >= self.kernel_size, "forward: windows need at least kernel_size frames"
    return self.normalise(torch.mean(self.conv.forward(x.permute(0, 2, 1)), -1))

def compute_checksum(self) -> str:
    return self.tensor_checksum("conv.weight", self.conv.weight) + self.tensor_checksum("conv.bias", self.conv.bias) + self.shape_checksum()
)JIT";

// The release's nn.Conv1d(inDims, outDims, kernel_size=w): stride 1, no padding.
constexpr const char* kConv = R"JIT(
def forward(self, x: Tensor) -> Tensor:
    return torch.conv1d(x, self.weight, self.bias)
)JIT";

}  // namespace

void export_sequence_torchscript(SequenceDescriptor model, const std::string& path, const ExportProvenance& provenance) {
  model->to(torch::kCPU);
  torch::jit::Module module("SeqMatchNetSequenceDescriptor");
  std::map<std::string, torch::Tensor> parameters;
  const char* source = kSmoothing;
  if (model->kind() == ModelKind::kDelta) source = kDelta;
  if (model->kind() == ModelKind::kSeqNet) {
    torch::jit::Module conv("Conv1d");
    parameters["conv.weight"] = model->conv()->weight.detach().clone().contiguous();
    parameters["conv.bias"] = model->conv()->bias.detach().clone().contiguous();
    conv.register_parameter("weight", parameters["conv.weight"], /*is_buffer=*/false);
    conv.register_parameter("bias", parameters["conv.bias"], /*is_buffer=*/false);
    conv.define(kConv);
    module.register_module("conv", conv);
    source = kSeqNet;
  }
  module.register_attribute("kernel_size", c10::IntType::get(), model->kernel_size());
  register_export_metadata(module, choice_name(model->kind()), model->seq_len(), model->in_dim(), model->out_dim(),
                           parameters, provenance);
  finish_export(module, std::string(kNormalise) + source + kOnlineCommonSource + kOnlineWindowSource, path);
}

}  // namespace seqmatchnet
