#pragma once
// The precision of the heavy matrix products: the single-frame distance matrix behind every
// retrieval, mining and validation, and (train.precision) the model's forward and backward pass.
//
//   fp32  float32 throughout (on AVX-512 CPUs retrieval's products are oneDNN's float32 matmul,
//         which outran LibTorch's BLAS there: runtime/onednn_matmul.h);
//   bf16  bfloat16 operands, float32 accumulation inside oneDNN or cuBLAS. On a CPU where oneDNN
//         has a bf16 matmul (AVX-512 CPUs; auto picks bf16 on those with avx512_bf16 or AMX) the
//         distance products are oneDNN's own, with a float32 result: the distances of the rounded
//         rows themselves (match/bf16_distance_operand.h: a frame lies ~0 from its duplicate);
//         elsewhere (CUDA, emulated CPUs) LibTorch's product of the same operands, whose -d^2/2 is
//         rounded to bfloat16. The transform's own product (its forward in training, eval, match
//         and export, through autograd) is LibTorch's, whose result is rounded to bfloat16 (8
//         bits of mantissa: a cosine moves by up to ~0.004) and converted back. The image
//         models (model.kind cnn and image_model, and describe's TorchScript model) run through
//         LibTorch's autocast (runtime/bf16_autocast.h): bf16 convolutions and linear layers,
//         float32 descriptors out (the cnn's final pooling and norm in float32). Distances,
//         Eq. 4 sums, norms of descriptors, the loss, optimiser state and checkpoints stay float32;
//   auto  the default of train.precision, eval.precision, data.describe.precision, match,
//         describe and bench: bf16 where the hardware computes it natively (a CPU with
//         amx_bf16 or avx512_bf16, or a CUDA device), fp32 elsewhere, where bf16 would be
//         emulated and slower.
//
// The choice is a scope, not an argument threaded through every retriever:
//
//   const ProductPrecisionScope scope(resolve_precision(options.eval.precision, device));
//   ... every frame_distance_matrix() in this thread now uses it; product_precision() says which.

#include <optional>
#include <string>

#include <torch/torch.h>

#include "seqmatchnet/runtime/onednn_matmul.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

// The bfloat16 instructions a CPU has, from its /proc/cpuinfo flags.
struct CpuBf16Features {
  bool avx512_bf16 = false;  // AVX512_BF16: vdpbf16ps (Cooper Lake, Sapphire Rapids, Zen 4 and later)
  bool amx_bf16 = false;     // AMX tiles with bf16 (Sapphire Rapids and later)
  bool native() const { return avx512_bf16 || amx_bf16; }
  std::string flags() const;  // "avx512_bf16 amx_bf16", "none"
};

// From a "flags : fpu vme ..." line or the whole of /proc/cpuinfo (whole words only).
CpuBf16Features cpu_bf16_features_from(const std::string& cpuinfo);
// This machine's (read once).
const CpuBf16Features& cpu_bf16_features();

// fp32 or bf16: `requested` itself, or for auto the choice above for `device` and `cpu`. bf16
// asked for by name on a CPU without bf16 instructions is kept, with one warning per process
// (its products are emulated, far below float32's rate; docs/performance.md).
Precision resolve_precision(Precision requested, const torch::Device& device,
                            const CpuBf16Features& cpu = cpu_bf16_features());

// The precision of this thread's products (fp32 unless a scope says otherwise).
Precision product_precision();

class ProductPrecisionScope {
 public:
  explicit ProductPrecisionScope(Precision resolved);  // fp32 or bf16 (auto is resolved first)
  ~ProductPrecisionScope();
  ProductPrecisionScope(const ProductPrecisionScope&) = delete;
  ProductPrecisionScope& operator=(const ProductPrecisionScope&) = delete;

 private:
  Precision previous_;
};

// a @ b in this thread's product precision, as float32: [n, k] x [k, m] -> [n, m].
torch::Tensor product(const torch::Tensor& a, const torch::Tensor& b);

// Whether product() in bf16 writes float32 results on this machine's CPU (oneDNN's bf16 matmul),
// rather than LibTorch's bf16-rounded ones.
bool bf16_product_keeps_float32();

// The operands with which a @ b_rows^T goes through oneDNN's matmul (runtime/onednn_matmul.h), or
// nothing where LibTorch's product is used. Both must be 2-D float32 CPU tensors outside autograd;
// then bf16 goes through oneDNN wherever it has the matmul, and fp32 where its kernel is the
// faster one (AVX-512 CPUs).
std::optional<OnednnOperands> onednn_product_operands(const torch::Tensor& a, const torch::Tensor& b_rows);

// For logs: "fp32", "bf16 (float32 results through oneDNN)" or "bf16 (results rounded to bf16)"
// for retrieval's products on `device`.
std::string precision_description(Precision resolved, const torch::Device& device);

}  // namespace seqmatchnet
