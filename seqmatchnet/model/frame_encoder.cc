#include "seqmatchnet/model/frame_encoder.h"

#include <algorithm>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

FrameEncoder as_frame_encoder(const Model& model) {
  return FrameEncoder(std::dynamic_pointer_cast<FrameEncoderImpl>(model.is_empty() ? nullptr : model.ptr()));
}

const torch::Tensor& frames_of(const Traversal& t, FrameEncoder encoder) {
  if (encoder.is_empty() || encoder->input() == ModelInput::kDescriptors) return t.descriptors;
  return pixels_of(t, encoder->kind());
}

const torch::Tensor& pixels_of(const Traversal& t, ModelKind kind) {
  if (!t.has_pixels()) {
    throw UserError(t.name + ": model.kind " + choice_name(kind) +
                    " reads pixels, and this traversal has none (give data.reference/query.pixels: an [N, H, W] "
                    "or [N, H, W, 3] uint8 .npy, or images)");
  }
  return t.pixels;
}

torch::Tensor embed_frames(FrameEncoder encoder, const torch::Tensor& frames, const torch::Device& device,
                           int64_t chunk) {
  if (!encoder.is_empty()) chunk = std::min(chunk, encoder->inference_chunk());
  return map_row_chunks(frames, chunk, [&](const torch::Tensor& rows) {
    const torch::Tensor x = rows.to(device);
    return encoder.is_empty() ? l2_normalise(x) : encoder->forward(x);
  });
}

torch::Tensor embed_traversal_frames(FrameEncoder encoder, const Traversal& t, const torch::Device& device) {
  return embed_frames(encoder, frames_of(t, encoder), device);
}

std::vector<torch::Tensor> trainable_parameters(const torch::nn::Module& module) {
  std::vector<torch::Tensor> out;
  for (const torch::Tensor& p : module.parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

}  // namespace seqmatchnet
