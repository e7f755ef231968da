#pragma once
// Descriptor files straight into tensors and tensors straight into files, with no Matrix copy
// in between: what `match` reads (two [N, D] descriptor files) and writes (an [N, M] distance
// matrix) is hundreds of MB, and each extra copy of it costs a full pass plus first-touch page
// faults, which can take longer than the matrix product itself (docs/performance.md).

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/data/io/matrix_io.h"

namespace seqmatchnet {

// read_descriptor_matrix (matrix_io.h) as a new [N, D] float32 CPU tensor: the same checks and
// errors. A .npy file is read straight into the tensor's memory, which is not zeroed first.
torch::Tensor read_descriptor_tensor(const std::string& spec, DescriptorStats* stats = nullptr);

// write_matrix (matrix_io.h) of a 2-D float32, float64 or int64 tensor, any device or layout.
// A contiguous CPU tensor is written from its own memory; others are first made so.
// Other dtypes and ranks are programming errors (std::logic_error): convert with .to() first.
void write_tensor(const std::string& spec, const torch::Tensor& t);

}  // namespace seqmatchnet
