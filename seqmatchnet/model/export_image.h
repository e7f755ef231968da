#pragma once
// TorchScript export of an image model (model.kind cnn or image_model): a file a robot loads with
// torch.jit.load and feeds camera frames, needing nothing else of ours.
//
// The module has
//   forward(images: Tensor[B, 3, H, W]) -> Tensor[B, out_dim]
//       L2-normalised descriptors of RGB images in [0, 1] normalised per channel with
//       input_mean / input_std, exactly what `seqmatchnet describe --model` (and torchvision)
//       feed a model, so `describe --model export.pt` describes image folders with it
//   embed_pixels(pixels: Tensor[B, H, W, C]) -> Tensor[B, out_dim]
//       the same from 8-bit frames (C 1 or 3) as training read them (uint8, or float 0..255)
//   match(reference: Tensor[N, out_dim], query: Tensor[M, out_dim]) -> Tensor[N, M]
//       the Eq. 4 sequence distance matrix of two traversals' descriptors (forward's outputs),
//       with the release's borders; raises if either has fewer than seq_len rows
//   match_online(reference, window) and the transform's other trailing-window methods over these
//       descriptors (export_online.h)
//   verify(), compute_checksum(), and the attributes every export has (export.h), with
//   kind "cnn" or "image_model", in_dim the values per frame (H * W * C), image_height,
//   image_width, image_channels (of the training frames), input_mean and input_std (List[float]).
//   A cnn's verify() covers all its parameters; a backbone's covers the head, and
//   parameter_sha256 lists every parameter, the backbone's included (`seqmatchnet info` checks
//   them all).

#include <cstdint>
#include <string>

#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/frame_encoder.h"

namespace seqmatchnet {

// Writes the export of `model` (an image encoder; moved to the CPU) to `path`, atomically.
// `channels`: the training frames' channel count (pixel_channels_of).
void export_image_torchscript(FrameEncoder model, int64_t seq_len, const std::string& path,
                              const ExportProvenance& provenance = {});

}  // namespace seqmatchnet
