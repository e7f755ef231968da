#include "seqmatchnet/model/model_options.h"

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

void ModelOptions::check(const std::string& prefix) const {
  require(out_dim >= 0, prefix, "out_dim", "0 (same as the input) or a positive integer, got " + std::to_string(out_dim));
  require(!is_fixed_kind(kind) || out_dim == 0, prefix, "out_dim",
          "0 for model.kind " + choice_name(kind) + " (no parameters: its output has the input's dimension), got " +
              std::to_string(out_dim));
  require(kernel_size >= 1, prefix, "kernel_size", "a temporal width >= 1, got " + std::to_string(kernel_size));
  require(kind == ModelKind::kSeqNet || kernel_size == 1, prefix, "kernel_size",
          "1 for model.kind " + choice_name(kind) + " (only seqnet has a temporal kernel), got " +
              std::to_string(kernel_size));
  if (kind == ModelKind::kCnn) cnn.check(config_key(prefix, "cnn"));
  require(kind != ModelKind::kImageModel || !image_model.empty(), prefix, "image_model",
          "a TorchScript backbone file for model.kind image_model (forward: [B, 3, H, W] images -> [B, D])");
  require(kind == ModelKind::kImageModel || image_model.empty(), prefix, "image_model",
          "no file unless model.kind is image_model (it would be ignored), got '" + image_model + "'");
  require(kind == ModelKind::kImageModel || freeze.empty(), prefix, "freeze",
          "no prefixes unless model.kind is image_model (only a backbone has layers to freeze)");
  require(kind == ModelKind::kImageModel || head == ImageHead::kNone, prefix, "head",
          "none unless model.kind is image_model (cnn: model.out_dim > 0 adds its linear layer)");
  require(kind != ModelKind::kImageModel || head == ImageHead::kLinear || out_dim == 0, prefix, "out_dim",
          "0 with model.head none (the backbone's output is used as it is), or set model.head: linear");
  for (const auto& [key, v] : {std::pair{"input_mean", &input_mean}, {"input_std", &input_std}}) {
    require(v->size() == 3, prefix, key, "three numbers (R, G, B), got " + std::to_string(v->size()));
  }
  for (double s : input_std) require(s > 0, prefix, "input_std", "positive values, got " + std::to_string(s));
}

}  // namespace seqmatchnet
