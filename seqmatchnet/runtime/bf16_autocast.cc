#include "seqmatchnet/runtime/bf16_autocast.h"

#include <ATen/autocast_mode.h>

#include "seqmatchnet/runtime/precision.h"

namespace seqmatchnet {

Bf16Autocast::Bf16Autocast(c10::DeviceType device, bool on)
    : on_(on && (device == c10::DeviceType::CPU || device == c10::DeviceType::CUDA)),
      cuda_(device == c10::DeviceType::CUDA) {
  if (!on_) return;
  was_enabled_ = cuda_ ? at::autocast::is_enabled() : at::autocast::is_cpu_enabled();
  previous_dtype_ = cuda_ ? at::autocast::get_autocast_gpu_dtype() : at::autocast::get_autocast_cpu_dtype();
  if (cuda_) {
    at::autocast::set_enabled(true);
    at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
  } else {
    at::autocast::set_cpu_enabled(true);
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  }
  at::autocast::increment_nesting();
}

Bf16Autocast::Bf16Autocast(c10::DeviceType device) : Bf16Autocast(device, product_precision() == Precision::kBf16) {}

Bf16Autocast::~Bf16Autocast() {
  if (!on_) return;
  // As torch.autocast's __exit__: the cast weights are dropped with the outermost scope.
  if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  if (cuda_) {
    at::autocast::set_enabled(was_enabled_);
    at::autocast::set_autocast_gpu_dtype(previous_dtype_);
  } else {
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(previous_dtype_);
  }
}

}  // namespace seqmatchnet
