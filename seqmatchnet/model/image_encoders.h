#pragma once
// The image models (model.kind cnn, image_model): built for frames like `pixels`, and rebuilt
// from the record a checkpoint keeps of them.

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
FrameEncoder make_image_encoder(const ModelOptions& model, const torch::Tensor& pixels);

// The image encoder `record` describes (record.kind cnn or image_model, as CnnEncoderImpl::record
// and BackboneEncoderImpl::record write it), with freshly initialised parameters (a checkpoint
// then loads its own). UserError("<what>: ...") for a record this seqmatchnet cannot rebuild.
FrameEncoder rebuild_image_encoder(const ModelRecord& record, const std::string& what);

// The channels of the pixels model.kind reads: cnn its in_channels, image_model 3, others 0 (none).
int64_t pixel_channels_for(const ModelOptions& model);

// The channels of the pixels `model` reads (a cnn's in_channels, a backbone's 3); 0 for an
// empty model and for models of descriptors.
int64_t pixel_channels_of(const Model& model);

}  // namespace seqmatchnet
