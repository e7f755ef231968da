#include "seqmatchnet/model/image_encoders.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/model/backbone_encoder.h"
#include "seqmatchnet/model/cnn_encoder.h"

namespace seqmatchnet {

FrameEncoder make_image_encoder(const TransformOptions& model, const torch::Tensor& pixels) {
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

int64_t pixel_channels_for(const TransformOptions& model) {
  if (model.kind == ModelKind::kCnn) return model.cnn.in_channels;
  return model.kind == ModelKind::kImageModel ? 3 : 0;
}

int64_t pixel_channels_of(FrameEncoder encoder) {
  if (!is_image_encoder(encoder)) return 0;
  if (const auto* cnn = dynamic_cast<const CnnEncoderImpl*>(encoder.get())) return cnn->options().in_channels;
  return 3;
}

bool is_image_encoder(FrameEncoder encoder) {
  return !encoder.is_empty() && encoder->input() == FrameInput::kPixels;
}

ImageEncoderRecord record_image_encoder(FrameEncoder encoder) {
  ImageEncoderRecord r;
  r.kind = encoder->kind_name();
  if (const auto* cnn = dynamic_cast<const CnnEncoderImpl*>(encoder.get())) {
    r.config_json = nlohmann::json{{"cnn", cnn_json(cnn->options())}, {"height", cnn->height()}, {"width", cnn->width()},
                                   {"out_dim", cnn->requested_out_dim()}}
                        .dump();
    return r;
  }
  const auto* b = dynamic_cast<const BackboneEncoderImpl*>(encoder.get());
  r.config_json = nlohmann::json{{"image_model", b->name()},
                                 {"freeze", b->options().freeze},
                                 {"head", choice_name(b->options().head)},
                                 {"out_dim", b->options().out_dim},
                                 {"input_mean", b->options().mean},
                                 {"input_std", b->options().std},
                                 {"height", b->height()},
                                 {"width", b->width()}}
                      .dump();
  r.backbone = b->bytes();
  return r;
}

FrameEncoder rebuild_image_encoder(const ImageEncoderRecord& record, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(record.config_json);
    if (record.kind == "cnn") {
      return CnnEncoder(cnn_from_json(j.at("cnn"), what), j.at("height").get<int64_t>(), j.at("width").get<int64_t>(),
                        j.at("out_dim").get<int64_t>());
    }
    if (record.kind == "image_model") {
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
  throw UserError(what + ": model_kind '" + record.kind + "' is not an image model this seqmatchnet builds (cnn, image_model)");
}

}  // namespace seqmatchnet
