#include "seqmatchnet/model/export_model.h"

#include <fmt/format.h>

#include "seqmatchnet/model/export_image.h"
#include "seqmatchnet/model/export_sequence.h"
#include "seqmatchnet/model/frame_encoder.h"
#include "seqmatchnet/model/sequence_descriptor.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {

std::string export_model(const Model& model, int64_t seq_len, const std::string& path,
                         const ExportProvenance& provenance) {
  if (const SequenceDescriptor windows = as_sequence_descriptor(model)) {
    // A window model describes windows of any length >= its kernel: seq_len is the L it records.
    export_sequence_torchscript(windows, path, provenance);
    return fmt::format("wrote {} ({}, {} -> {} dims, kernel {}, L = {}): torch.jit.load(\"{}\") in Python", path,
                       choice_name(windows->kind()), windows->in_dim(), windows->out_dim(), windows->kernel_size(),
                       windows->seq_len(), path);
  }
  if (model->input() == ModelInput::kPixels) {
    export_image_torchscript(as_frame_encoder(model), seq_len, path, provenance);
    return fmt::format("wrote {} ({}, frames -> {} dims, seq_len {}): forward(images [B, 3, H, W]) and "
                       "embed_pixels(frames [B, H, W, C]) in Python or C++, or `seqmatchnet describe --model {}`",
                       path, choice_name(model->kind()), model->out_dim(), seq_len, path);
  }
  const auto transform = std::dynamic_pointer_cast<SeqMatchTransformImpl>(model.ptr());
  if (!transform) throw std::logic_error("export_model: a per-frame model of descriptors that is not the transform");
  export_torchscript(SeqMatchTransform(transform), seq_len, path, provenance);
  return fmt::format("wrote {} ({} -> {} dims, seq_len {}): torch.jit.load(\"{}\") in Python, torch::jit::load in C++",
                     path, model->in_dim(), model->out_dim(), seq_len, path);
}

}  // namespace seqmatchnet
