#pragma once
// The machine a command computes on: the torch device and LibTorch's thread count.

#include <cstdint>
#include <string>

#include <torch/torch.h>

namespace seqmatchnet {

// The torch device `device` names (cpu | cuda | cuda:N); UserError when CUDA is asked for but not
// available, or the text names no device.
torch::Device resolve_device(const std::string& device);

// Sets LibTorch's intra-op thread count: `threads`, or every hardware core when 0 (LibTorch's
// own default here is 1).
void configure_threads(int64_t threads);

}  // namespace seqmatchnet
