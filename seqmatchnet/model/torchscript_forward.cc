#include "seqmatchnet/model/torchscript_forward.h"

#include <exception>

namespace seqmatchnet {

c10::IValue forward_channels_last_or_as_is(torch::jit::Module& module, const torch::Tensor& x, bool& channels_last) {
  if (channels_last && x.dim() == 4) {
    try {
      return module.forward({x.contiguous(at::MemoryFormat::ChannelsLast)});
    } catch (const std::exception&) {
      channels_last = false;  // e.g. "view size is not compatible with input tensor's size and stride"
    }
  }
  return module.forward({x});
}

}  // namespace seqmatchnet
