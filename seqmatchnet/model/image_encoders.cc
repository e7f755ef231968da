#include "seqmatchnet/model/image_encoders.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/model/backbone_encoder.h"
#include "seqmatchnet/model/cnn_encoder.h"

namespace seqmatchnet {

FrameEncoder make_image_encoder(const ModelOptions& model, const torch::Tensor& pixels) {
  if (model.kind == ModelKind::kCnn) {
    CnnEncoder cnn(model.cnn, pixels.size(1), pixels.size(2), model.out_dim);
    spdlog::info("model: cnn, {} stages ({}), {}x{} frames -> {}-D ({} pooling{})", model.cnn.channels.size(),
                 fmt::format("{}", fmt::join(model.cnn.channels, "-")), pixels.size(2), pixels.size(1), cnn->out_dim(),
                 choice_name(model.cnn.pooling), model.out_dim > 0 ? ", linear head" : "");
    return cnn;
  }
  BackboneOptions o;
  o.freeze = model.freeze;
  o.head = model.head;
  o.out_dim = model.out_dim;
  o.mean = model.input_mean;
  o.std = model.input_std;
  BackboneEncoder backbone(read_backbone_file(model.image_model), model.image_model, o, pixels.slice(0, 0, 1));
  if (!backbone->head().is_empty() && model.init == TransformInit::kIdentity) {
    const torch::NoGradGuard no_grad;
    torch::nn::Linear& head = backbone->head();
    head->weight.copy_(torch::eye(head->weight.size(0), head->weight.size(1)));
    head->bias.zero_();
  }
  spdlog::info("model: image_model {} ({}-D{}), {} of {} parameter tensors frozen", model.image_model,
               backbone->backbone_dim(), backbone->head().is_empty() ? "" : fmt::format(", linear head to {}-D", backbone->out_dim()),
               backbone->frozen_parameters(), backbone->backbone().named_parameters(true).size());
  return backbone;
}

namespace {

nlohmann::json cnn_json(const CnnOptions& o) {
  return {{"channels", o.channels}, {"kernel", o.kernel},   {"pool", o.pool},
          {"in_channels", o.in_channels}, {"normalisation", choice_name(o.normalisation)},
          {"mean", o.mean}, {"std", o.std}, {"pooling", choice_name(o.pooling)},
          {"gem_p", o.gem_p}, {"clusters", o.clusters}};
}

CnnOptions cnn_from_json(const nlohmann::json& j, const std::string& what) {
  CnnOptions o;
  o.channels = j.at("channels").get<std::vector<int64_t>>();
  o.kernel = j.at("kernel").get<int64_t>();
  o.pool = j.at("pool").get<int64_t>();
  o.in_channels = j.at("in_channels").get<int64_t>();
  o.normalisation = parse_choice_or_throw<CnnNormalisation>(j.at("normalisation").get<std::string>(), what + ": normalisation");
  o.mean = j.at("mean").get<std::vector<double>>();
  o.std = j.at("std").get<std::vector<double>>();
  o.pooling = parse_choice_or_throw<CnnPooling>(j.at("pooling").get<std::string>(), what + ": pooling");
  o.gem_p = j.at("gem_p").get<double>();
  o.clusters = j.at("clusters").get<int64_t>();
  o.check(what + ": model.cnn");
  return o;
}

}  // namespace

int64_t pixel_channels_for(const ModelOptions& model) {
  if (model.kind == ModelKind::kCnn) return model.cnn.in_channels;
  return model.kind == ModelKind::kImageModel ? 3 : 0;
}

int64_t pixel_channels_of(const Model& model) {
  if (model.is_empty() || model->input() != ModelInput::kPixels) return 0;
  if (const auto* cnn = dynamic_cast<const CnnEncoderImpl*>(model.get())) return cnn->options().in_channels;
  return 3;
}

ModelRecord CnnEncoderImpl::record() const {
  const nlohmann::json config = {
      {"cnn", cnn_json(options_)}, {"height", height_}, {"width", width_}, {"out_dim", requested_out_dim_}};
  return {ModelKind::kCnn, height_ * width_ * options_.in_channels, out_dim_, 1, config.dump(), ""};
}

ModelRecord BackboneEncoderImpl::record() const {
  const nlohmann::json config = {{"image_model", name_},          {"freeze", options_.freeze},
                                 {"head", choice_name(options_.head)}, {"out_dim", options_.out_dim},
                                 {"input_mean", options_.mean},   {"input_std", options_.std},
                                 {"height", height_},             {"width", width_}};
  return {ModelKind::kImageModel, height_ * width_ * 3, out_dim_, 1, config.dump(), bytes_};
}

FrameEncoder rebuild_image_encoder(const ModelRecord& record, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(record.config_json);
    if (record.kind == ModelKind::kCnn) {
      return CnnEncoder(cnn_from_json(j.at("cnn"), what), j.at("height").get<int64_t>(), j.at("width").get<int64_t>(),
                        j.at("out_dim").get<int64_t>());
    }
    if (record.kind == ModelKind::kImageModel) {
      BackboneOptions o;
      o.freeze = j.at("freeze").get<std::vector<std::string>>();
      o.head = parse_choice_or_throw<ImageHead>(j.at("head").get<std::string>(), what + ": head");
      o.out_dim = j.at("out_dim").get<int64_t>();
      o.mean = j.at("input_mean").get<std::vector<double>>();
      o.std = j.at("input_std").get<std::vector<double>>();
      const torch::Tensor sample = torch::zeros({1, j.at("height").get<int64_t>(), j.at("width").get<int64_t>(), 3}, torch::kUInt8);
      return BackboneEncoder(record.backbone, what + " (its image_model " + j.at("image_model").get<std::string>() + ")", o,
                             sample);
    }
  } catch (const nlohmann::json::exception& e) {
    throw UserError(what + ": damaged: the image model's configuration does not read (" + std::string(e.what()) + ")");
  }
  throw UserError(what + ": model_kind '" + choice_name(record.kind) +
                  "' is not an image model this seqmatchnet builds (cnn, image_model)");
}

}  // namespace seqmatchnet
