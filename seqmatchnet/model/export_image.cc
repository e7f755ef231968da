#include "seqmatchnet/model/export_image.h"

#include <map>

#include <fmt/format.h>
#include <torch/script.h>

#include "seqmatchnet/model/backbone_encoder.h"
#include "seqmatchnet/model/cnn_encoder.h"
#include "seqmatchnet/model/export_metadata.h"
#include "seqmatchnet/model/export_online.h"

namespace seqmatchnet {

namespace {

// What both kinds share: the input conventions, the L2 norm and Eq. 4 of descriptors.
constexpr const char* kImageCommonSource = R"JIT(
def l2(self, y: Tensor) -> Tensor:
    return y / torch.clamp_min(torch.linalg_vector_norm(y, 2.0, [-1], True), 1e-12)

def unnormalise(self, images: Tensor) -> Tensor:
    mean = torch.tensor(self.input_mean, dtype=images.dtype, device=images.device).view([1, 3, 1, 1])
    std = torch.tensor(self.input_std, dtype=images.dtype, device=images.device).view([1, 3, 1, 1])
    return (images * std + mean) * 255.0

def to_channels(self, x: Tensor, channels: int) -> Tensor:
    if x.size(1) == channels:
        return x
    if channels == 1:
        weights = torch.tensor([0.299, 0.587, 0.114], dtype=x.dtype, device=x.device).view([1, 3, 1, 1])
        return (x * weights).sum(1, True)
    return x.expand([x.size(0), 3, x.size(2), x.size(3)])

def match(self, reference: Tensor, query: Tensor) -> Tensor:
    assert reference.size(0) >= self.seq_len and query.size(0) >= self.seq_len, "match: reference and query need at least seq_len frames each"
    return self.sequence_distances(reference, query)
)JIT";

// The cnn's layers, unrolled from its options. float32 is ScalarType 6.
std::string cnn_source(CnnEncoderImpl& cnn, std::map<std::string, torch::Tensor>* parameters) {
  const CnnOptions& o = cnn.options();
  std::string s = "\ndef normalise_pixels(self, x: Tensor) -> Tensor:\n";
  if (o.normalisation == CnnNormalisation::kStandardise) {
    s += "    flat = x.flatten(1)\n"
         "    centred = flat - flat.mean(1, True)\n"
         "    std = centred.pow(2).mean(1, True).sqrt()\n"
         "    return (centred / (std + 1e-6)).view_as(x)\n";
  } else {
    s += "    mean = torch.tensor(self.cnn_mean, dtype=x.dtype, device=x.device).view([1, -1, 1, 1])\n"
         "    std = torch.tensor(self.cnn_std, dtype=x.dtype, device=x.device).view([1, -1, 1, 1])\n"
         "    return (x - mean) / std\n";
  }
  s += "\ndef embed_normalised(self, x: Tensor) -> Tensor:\n";
  const size_t stages = cnn.convs().size();
  const int64_t pad = o.kernel / 2;
  for (size_t i = 0; i < stages; ++i) {
    s += fmt::format("    x = torch.conv2d(x, self.conv{0}_weight, self.conv{0}_bias, [1, 1], [{1}, {1}])\n", i, pad);
    (*parameters)[fmt::format("conv{}_weight", i)] = cnn.convs()[i]->weight;
    (*parameters)[fmt::format("conv{}_bias", i)] = cnn.convs()[i]->bias;
    if (i + 1 < stages) {
      s += "    x = torch.relu(x)\n";
      if (o.pool > 1) s += fmt::format("    x = torch.max_pool2d(x, [{0}, {0}], [{0}, {0}])\n", o.pool);
    }
  }
  if (o.pooling == CnnPooling::kFlatten) {
    s += "    x = torch.flatten(x, 1)\n";
  } else if (o.pooling == CnnPooling::kGem) {
    s += "    x = torch.clamp_min(x, 1e-6).pow(self.gem_p.view([1, 1, 1, 1])).mean([2, 3]).pow(1.0 / self.gem_p)\n";
    (*parameters)["gem_p"] = cnn.gem_p();
  } else {
    s += "    local = self.l2(x.flatten(2).transpose(1, 2))\n"
         "    assign = torch.softmax(torch.conv2d(x, self.vlad_assign_weight, self.vlad_assign_bias).flatten(2), 1)\n"
         "    vlad = torch.bmm(assign, local) - assign.sum(2, True) * self.vlad_centres.unsqueeze(0)\n"
         "    x = self.l2(vlad).flatten(1)\n";
    (*parameters)["vlad_assign_weight"] = cnn.vlad_assign()->weight;
    (*parameters)["vlad_assign_bias"] = cnn.vlad_assign()->bias;
    (*parameters)["vlad_centres"] = cnn.vlad_centres();
  }
  if (!cnn.head().is_empty()) {
    s += "    x = torch.matmul(x, self.head_weight.t()) + self.head_bias\n";
    (*parameters)["head_weight"] = cnn.head()->weight;
    (*parameters)["head_bias"] = cnn.head()->bias;
  }
  s += "    return self.l2(x)\n";
  s += fmt::format(R"JIT(
def embed_pixels(self, pixels: Tensor) -> Tensor:
    x = self.to_channels(pixels.to(6).permute([0, 3, 1, 2]), {0})
    return self.embed_normalised(self.normalise_pixels(x))

def forward(self, images: Tensor) -> Tensor:
    x = self.to_channels(self.unnormalise(images), {0})
    return self.embed_normalised(self.normalise_pixels(x))
)JIT",
                   o.in_channels);
  return s;
}

constexpr const char* kBackboneSource = R"JIT(
def embed_normalised(self, x: Tensor) -> Tensor:
    d = self.backbone.forward(x)
    if d.dim() == 4:
        d = torch.flatten(d, 1)
HEAD
    return self.l2(d)

def embed_pixels(self, pixels: Tensor) -> Tensor:
    x = self.to_channels(pixels.to(6).permute([0, 3, 1, 2]), 3) / 255.0
    mean = torch.tensor(self.input_mean, dtype=x.dtype, device=x.device).view([1, 3, 1, 1])
    std = torch.tensor(self.input_std, dtype=x.dtype, device=x.device).view([1, 3, 1, 1])
    return self.embed_normalised((x - mean) / std)

def forward(self, images: Tensor) -> Tensor:
    return self.embed_normalised(images)
)JIT";

std::string checksum_source(const std::map<std::string, torch::Tensor>& covered) {
  std::string s = "\ndef compute_checksum(self) -> str:\n    out = \"\"\n";
  for (const auto& [name, t] : covered) s += fmt::format("    out = out + self.tensor_checksum(\"{0}\", self.{0})\n", name);
  s += "    return out + \"shape:\" + str(self.in_dim) + \":\" + str(self.out_dim) + \":\" + str(self.seq_len) + \";\"\n";
  return s;
}

c10::List<double> double_list(const std::vector<double>& v) { return c10::List<double>(v); }

}  // namespace

void export_image_torchscript(FrameEncoder model, int64_t seq_len, const std::string& path,
                              const ExportProvenance& provenance) {
  model->to(torch::kCPU);
  model->eval();
  torch::jit::Module module("SeqMatchNetImageModel");
  std::map<std::string, torch::Tensor> parameters, covered;
  std::string source =
      std::string(kImageCommonSource) + kSequenceDistanceSource + kOnlineCommonSource + kOnlineFrameSource;
  int64_t height = 0, width = 0, channels = 3;
  std::vector<double> mean = {0.485, 0.456, 0.406}, std = {0.229, 0.224, 0.225};  // describe's defaults
  if (auto* cnn = dynamic_cast<CnnEncoderImpl*>(model.get())) {
    source += cnn_source(*cnn, &covered);
    height = cnn->height();
    width = cnn->width();
    channels = cnn->options().in_channels;
    std::vector<double> cnn_mean = cnn->options().mean, cnn_std = cnn->options().std;
    cnn_mean.resize(static_cast<size_t>(channels), cnn_mean[0]);
    cnn_std.resize(static_cast<size_t>(channels), cnn_std[0]);
    module.register_attribute("cnn_mean", c10::ListType::ofFloats(), double_list(cnn_mean));
    module.register_attribute("cnn_std", c10::ListType::ofFloats(), double_list(cnn_std));
    for (auto& [name, t] : covered) {
      t = t.detach().clone().contiguous();
      module.register_parameter(name, t, /*is_buffer=*/false);
    }
    parameters = covered;
  } else {
    auto* backbone = dynamic_cast<BackboneEncoderImpl*>(model.get());
    height = backbone->height();
    width = backbone->width();
    mean = backbone->options().mean;
    std = backbone->options().std;
    torch::jit::Module copy = backbone->backbone().clone();
    copy.eval();
    module.register_module("backbone", copy);
    for (const auto& p : copy.named_parameters(/*recurse=*/true)) parameters["backbone." + p.name] = p.value;
    std::string head;
    if (!backbone->head().is_empty()) {
      covered["head_weight"] = backbone->head()->weight.detach().clone().contiguous();
      covered["head_bias"] = backbone->head()->bias.detach().clone().contiguous();
      for (auto& [name, t] : covered) module.register_parameter(name, t, /*is_buffer=*/false);
      head = "    d = torch.matmul(d, self.head_weight.t()) + self.head_bias";
    }
    parameters.insert(covered.begin(), covered.end());
    std::string body = kBackboneSource;
    body.replace(body.find("HEAD"), 4, head);
    source += body;
  }
  module.register_attribute("input_mean", c10::ListType::ofFloats(), double_list(mean));
  module.register_attribute("input_std", c10::ListType::ofFloats(), double_list(std));
  module.register_attribute("image_height", c10::IntType::get(), height);
  module.register_attribute("image_width", c10::IntType::get(), width);
  module.register_attribute("image_channels", c10::IntType::get(), channels);
  register_export_metadata(module, choice_name(model->kind()), seq_len, height * width * channels, model->out_dim(), parameters,
                           provenance);
  finish_export(module, source + checksum_source(covered), path);
}

}  // namespace seqmatchnet
