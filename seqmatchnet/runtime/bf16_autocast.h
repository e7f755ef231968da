#pragma once
// LibTorch's autocast to bfloat16 (at::autocast) for the image models' layers, while this
// thread's products are in bf16 (runtime/precision.h). Autocast is what torch.autocast is in
// Python: convolutions, linear layers and matrix products take bf16 operands (float32
// accumulation inside oneDNN or cuBLAS) and give bf16 results. On the CPU (LibTorch 1.13) the
// ops after them mostly keep bf16 too: ReLU, max- and average pooling, batch and layer norm,
// softmax and normalize of a bf16 input give bf16; only a few losses run in float32. So a caller
// that wants its norms in float32 converts before them. Parameters, their gradients, batch norm's
// statistics and the optimiser state stay float32: autocast casts copies of the weights, cached
// while its outermost scope lives.
//
//   torch::Tensor features;
//   {
//     const Bf16Autocast autocast(x.device().type());  // on when product_precision() is bf16
//     features = stages->forward(x);                    // bf16
//   }
//   features = features.to(torch::kFloat32);            // the final pooling and the L2 norm in float32
//
// A scope covers one forward pass, never an optimiser step: autocast's copies of the weights are
// dropped when the outermost scope ends, so a weight changed in place is cast again next time.
// Scopes nest; each restores the state it found.

#include <c10/core/DeviceType.h>
#include <c10/core/ScalarType.h>

namespace seqmatchnet {

class Bf16Autocast {
 public:
  // On for `device`'s type (CPU or CUDA) when `on`; off (a no-op) otherwise.
  Bf16Autocast(c10::DeviceType device, bool on);
  // On when this thread's product precision is bf16.
  explicit Bf16Autocast(c10::DeviceType device);
  ~Bf16Autocast();
  Bf16Autocast(const Bf16Autocast&) = delete;
  Bf16Autocast& operator=(const Bf16Autocast&) = delete;

  bool on() const { return on_; }

 private:
  bool on_ = false;
  bool cuda_ = false;
  bool was_enabled_ = false;
  c10::ScalarType previous_dtype_ = c10::ScalarType::BFloat16;
};

}  // namespace seqmatchnet
