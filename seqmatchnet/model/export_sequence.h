#pragma once
// TorchScript export of the sequence-descriptor models (Smoothing, Delta, SeqNet S_L and S1;
// model/sequence_descriptor.h), beside the transform's (export.h), with the same metadata and
// checksums. The module has
//   forward(x: Tensor[B, L, D]) -> Tensor[B, out_dim]   the L2-normalised descriptor of each window
//   describe_trailing(frames: Tensor[N, D], frame_bounds: Tensor[N, 2]) -> Tensor[N, out_dim] and
//     match_online(reference, window: Tensor[w, D]) -> Tensor[N], match_online_bounded: trailing
//     windows of seq_len frames, the robot's mode (export_online.h)
//   attributes kind ("smoothing" | "delta" | "seqnet"), seq_len (the L it was trained or built
//     for; S1: 1), in_dim, out_dim, kernel_size, and export.h's checksum, parameter_sha256,
//     provenance, ... attributes; verify() and compute_checksum() as there
//   seqnet: a submodule `conv` holding the parameters, so that state_dict() has exactly the
//     keys and shapes of the authors' nn.Conv1d: conv.weight [out_dim, D, w], conv.bias [out_dim]
//     (parameter_sha256 is keyed by those names).

#include <cstdint>
#include <string>

#include "seqmatchnet/model/export.h"
#include "seqmatchnet/model/sequence_descriptor.h"

namespace seqmatchnet {

// Writes the TorchScript module of `model` (moved to the CPU) to `path`, atomically.
void export_sequence_torchscript(SequenceDescriptor model, const std::string& path,
                                 const ExportProvenance& provenance = {});

}  // namespace seqmatchnet
