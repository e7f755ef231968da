#include "seqmatchnet/provenance/runtime_info.h"

#include <dlfcn.h>

#include <torch/torch.h>
#include <torch/version.h>

namespace seqmatchnet {

namespace {

// Looked up at run time rather than linked: LibTorch reaches BLAS through libblas.so.3, which
// Debian's alternatives may point at OpenBLAS, BLIS or the reference BLAS.
template <class F>
F find_symbol(const char* name) {
  return reinterpret_cast<F>(::dlsym(RTLD_DEFAULT, name));
}

std::string library_of(void* symbol) {
  Dl_info info{};
  if (symbol && ::dladdr(symbol, &info) != 0 && info.dli_fname) return info.dli_fname;
  return "unknown";
}

}  // namespace

RuntimeInfo runtime_info() {
  RuntimeInfo r;
  r.libtorch = TORCH_VERSION;
  r.torch_threads = torch::get_num_threads();
  r.blas_library = library_of(::dlsym(RTLD_DEFAULT, "sgemm_"));
  using ConfigFn = char* (*)();
  using ThreadsFn = int (*)();
  if (const auto config = find_symbol<ConfigFn>("openblas_get_config")) {
    r.blas = config();  // "OpenBLAS 0.3.21 DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64"
    if (const auto threads = find_symbol<ThreadsFn>("openblas_get_num_threads")) r.blas_threads = threads();
  } else {
    r.blas = r.blas_library;
  }
  return r;
}

std::string device_support() {
  if (!at::hasCUDA()) return "cpu; cuda: not built in";
  const int64_t n = static_cast<int64_t>(torch::cuda::device_count());
  if (n == 0) return "cpu; cuda: built in, no device visible";
  return "cpu; cuda: " + std::to_string(n) + (n == 1 ? " device" : " devices");
}

}  // namespace seqmatchnet
