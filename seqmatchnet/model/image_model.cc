#include "seqmatchnet/model/image_model.h"

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/model/torchscript_forward.h"
#include "seqmatchnet/runtime/bf16_autocast.h"
#include "seqmatchnet/runtime/error_line.h"

namespace seqmatchnet {

namespace {

std::string shape_of(const torch::Tensor& t) { return fmt::format("[{}]", fmt::join(t.sizes(), ", ")); }

}  // namespace

ImageModel::ImageModel(const std::string& path, const torch::Device& device, Precision precision)
    : path_(path), device_(device), precision_(precision) {
  if (precision == Precision::kAuto) throw std::logic_error("ImageModel: resolve precision auto first");
  if (!std::filesystem::is_regular_file(path)) throw UserError(path + ": image model not found (expected a TorchScript .pt file)");
  try {
    module_ = torch::jit::load(path, device);
  } catch (const c10::Error& e) {
    throw UserError(path + ": not a TorchScript module (save it from Python with torch.jit.script(model).save(path) "
                           "or torch.jit.trace): " + first_error_line(e, 200));
  }
  module_.eval();
}

torch::Tensor ImageModel::describe(const torch::Tensor& images, const std::string& what) {
  torch::NoGradGuard no_grad;
  c10::IValue out;
  try {
    const Bf16Autocast autocast(device_.type(), precision_ == Precision::kBf16);
    out = forward_channels_last_or_as_is(module_, images.to(device_), channels_last_);
  } catch (const std::exception& e) {  // c10::Error, or a `raise` in the model's TorchScript (JITException)
    throw UserError(path_ + ": forward failed on " + shape_of(images) + " images from " + what + ": " +
                    first_error_line(e, std::string::npos));
  }
  if (!out.isTensor())
    throw UserError(path_ + ": forward returned " + out.tagKind() + ", expected a [B, D] descriptor tensor");
  torch::Tensor d = out.toTensor();
  const int64_t b = images.size(0);
  if (d.dim() == 4 && d.size(2) == 1 && d.size(3) == 1) d = d.flatten(1);
  if (d.dim() != 2 || d.size(0) != b)
    throw UserError(path_ + ": forward returned " + shape_of(d) + " for " + shape_of(images) + " images, expected [" +
                    std::to_string(b) + ", D] (or [" + std::to_string(b) + ", D, 1, 1])");
  d = d.to(torch::kCPU, torch::kFloat32).contiguous();
  if (!torch::isfinite(d).all().item<bool>())
    throw UserError(path_ + ": descriptors of the batch from " + what + " contain NaN or Inf");
  return d;
}

}  // namespace seqmatchnet
