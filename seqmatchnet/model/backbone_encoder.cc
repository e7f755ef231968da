#include "seqmatchnet/model/backbone_encoder.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/model/pixel_input.h"
#include "seqmatchnet/model/torchscript_forward.h"
#include "seqmatchnet/runtime/bf16_autocast.h"
#include "seqmatchnet/runtime/error_line.h"

namespace seqmatchnet {

namespace {

std::string registered_name(std::string dotted) {
  std::replace(dotted.begin(), dotted.end(), '.', '_');
  return "backbone_" + dotted;  // "layer1.0.weight" -> "backbone_layer1_0_weight"
}

}  // namespace

std::string read_backbone_file(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw UserError(path + ": image model not found (expected a TorchScript .pt file)");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (!in.good() && !in.eof()) throw UserError(path + ": could not be read");
  return bytes.str();
}

BackboneEncoderImpl::BackboneEncoderImpl(const std::string& bytes, const std::string& name, const BackboneOptions& options,
                                         const torch::Tensor& sample)
    : bytes_(bytes), name_(name), options_(options), height_(sample.size(1)), width_(sample.size(2)) {
  try {
    std::istringstream in(bytes_);
    backbone_ = torch::jit::load(in, torch::kCPU);
  } catch (const std::exception& e) {
    throw UserError(name + ": not a TorchScript module (save it from Python with torch.jit.script(model).save(path) "
                           "or torch.jit.trace): " + first_error_line(e, 200));
  }
  std::vector<bool> prefix_used(options.freeze.size(), false);
  for (const auto& p : backbone_.named_parameters(/*recurse=*/true)) {
    torch::Tensor t = p.value;
    bool frozen = false;
    for (size_t k = 0; k < options.freeze.size(); ++k) {
      if (p.name.rfind(options.freeze[k], 0) == 0) frozen = prefix_used[k] = true;
    }
    t.set_requires_grad(!frozen);
    frozen_ += frozen ? 1 : 0;
    register_parameter(registered_name(p.name), t, /*requires_grad=*/!frozen);
  }
  for (size_t k = 0; k < options.freeze.size(); ++k) {
    if (!prefix_used[k]) {
      std::string names;
      int shown = 0;
      for (const auto& p : backbone_.named_parameters(true)) {
        if (shown++ < 4) names += (names.empty() ? "" : ", ") + p.name;
      }
      throw UserError("model.freeze: '" + options.freeze[k] + "' starts no parameter name of " + name +
                      " (its parameters: " + names + (shown > 4 ? ", ..." : "") + ")");
    }
  }
  for (const auto& b : backbone_.named_buffers(/*recurse=*/true)) register_buffer(registered_name(b.name), b.value);
  torch::NoGradGuard no_grad;
  backbone_.eval();
  const torch::Tensor input = normalise_channels(pixels_to_nchw(sample, 3, name) / 255.0, options.mean, options.std);
  // In eval mode a channels-last pass that fails (a `.view` of the maps) leaves no trace in the
  // batch-norm statistics, so the layout is settled here rather than in a training pass.
  try {
    forward_channels_last_or_as_is(backbone_, input, channels_last_);
  } catch (const std::exception&) {
    // run_backbone below names the error
  }
  const torch::Tensor probe = run_backbone(input);
  backbone_dim_ = probe.size(1);
  out_dim_ = backbone_dim_;
  if (options.head == ImageHead::kLinear) {
    out_dim_ = options.out_dim > 0 ? options.out_dim : backbone_dim_;
    head_ = register_module("head", torch::nn::Linear(backbone_dim_, out_dim_));
  }
  inference_chunk_ = 64;
}

torch::Tensor BackboneEncoderImpl::run_backbone(const torch::Tensor& x) {
  c10::IValue out;
  try {
    // The backbone's layers as torch.autocast runs them, under bf16 products; float32 out below.
    const Bf16Autocast autocast(x.device().type());
    // Channels-last in bf16 where the backbone takes it (the constructor's probe found out):
    // LibTorch 1.13's bf16 max-pooling is a scalar loop on NCHW. fp32 keeps NCHW, and its results
    // those of earlier runs.
    out = autocast.on() ? forward_channels_last_or_as_is(backbone_, x, channels_last_) : backbone_.forward({x});
  } catch (const std::exception& e) {
    throw UserError(fmt::format("{}: forward failed on [{}] images: {}", name_, fmt::join(x.sizes(), ", "),
                                first_error_line(e, std::string::npos)));
  }
  if (!out.isTensor()) throw UserError(name_ + ": forward returned " + out.tagKind() + ", expected a [B, D] descriptor tensor");
  torch::Tensor d = out.toTensor();
  if (d.dim() == 4 && d.size(2) == 1 && d.size(3) == 1) d = d.flatten(1);
  if (d.dim() != 2 || d.size(0) != x.size(0)) {
    throw UserError(fmt::format("{}: forward returned [{}] for [{}] images, expected [{}, D] (or [{}, D, 1, 1])", name_,
                                fmt::join(d.sizes(), ", "), fmt::join(x.sizes(), ", "), x.size(0), x.size(0)));
  }
  return d.to(torch::kFloat32);
}

torch::Tensor BackboneEncoderImpl::forward(const torch::Tensor& frames) {
  return forward_normalised(normalise_channels(pixels_to_nchw(frames, 3, name_) / 255.0, options_.mean, options_.std));
}

torch::Tensor BackboneEncoderImpl::forward_normalised(const torch::Tensor& x) {
  torch::Tensor d = run_backbone(x);
  if (!head_.is_empty()) {
    const Bf16Autocast autocast(d.device().type());
    d = head_->forward(d).to(torch::kFloat32);
  }
  return l2_normalise(d);
}

void BackboneEncoderImpl::train(bool on) {
  FrameEncoderImpl::train(on);
  backbone_.train(on);
}

}  // namespace seqmatchnet
