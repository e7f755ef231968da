#pragma once
// Builds the image model model.kind asks for (cnn, image_model) for frames like `pixels`.

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

// pixels: [N, H, W, C] uint8 frames the model will read (their size fixes a cnn's flatten
// pooling; one of them probes a backbone's output dimension). model.kind must be an image kind.
// A backbone's head starts at the identity (truncated when out_dim < D) when model.init is
// identity, so training starts from the backbone's own descriptors; a cnn starts from LibTorch's
// default initialisation (seeded by the experiment's seed).
FrameEncoder make_image_encoder(const TransformOptions& model, const torch::Tensor& pixels);

// What rebuilds an image encoder: its kind's options and the frames' size as JSON text, and for
// a backbone the TorchScript file's bytes. Checkpoints store both (train/checkpoint.h).
struct ImageEncoderRecord {
  std::string kind;          // cnn | image_model
  std::string config_json;   // {"cnn": {...}, "height": H, "width": W, "out_dim": ...} or the backbone's
  std::string backbone;      // image_model: the TorchScript file's contents; "" for cnn
};
ImageEncoderRecord record_image_encoder(FrameEncoder encoder);

// The encoder `record` describes, with freshly initialised parameters (a checkpoint then loads
// its own). UserError("<what>: ...") for a record this seqmatchnet cannot rebuild.
FrameEncoder rebuild_image_encoder(const ImageEncoderRecord& record, const std::string& what);

// The channels of the pixels model.kind reads: cnn its in_channels, image_model 3, others 0 (none).
int64_t pixel_channels_for(const TransformOptions& model);

// The channels of the pixels `encoder` reads (a cnn's in_channels, a backbone's 3); 0 for an
// empty encoder or a transform.
int64_t pixel_channels_of(FrameEncoder encoder);

// True when `encoder` is a cnn or a TorchScript backbone.
bool is_image_encoder(FrameEncoder encoder);

}  // namespace seqmatchnet
