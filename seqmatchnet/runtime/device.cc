#include "seqmatchnet/runtime/device.h"

#include <algorithm>
#include <thread>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

torch::Device resolve_device(const std::string& device) {
  if (device == "cpu") return torch::kCPU;
  if (!torch::cuda::is_available()) {
    throw UserError("device: '" + device + "' requested but no CUDA device is available (use device: cpu)");
  }
  try {
    return torch::Device(device);
  } catch (const c10::Error&) {
    throw UserError("device: expected cpu, cuda or cuda:N, got '" + device + "'");
  }
}

void configure_threads(int64_t threads) {
  const int64_t n = threads > 0 ? threads : std::max<int64_t>(1, std::thread::hardware_concurrency());
  torch::set_num_threads(static_cast<int>(n));
}

}  // namespace seqmatchnet
