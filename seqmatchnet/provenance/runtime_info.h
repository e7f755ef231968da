#pragma once
// The numerical libraries this process computes with: LibTorch's version, which BLAS the
// matrix products run on (OpenBLAS, its build options and threads, or another library), and
// the threads LibTorch uses. Results can differ in the last digits between BLAS builds, so a
// run records which one it had.

#include <cstdint>
#include <string>

namespace seqmatchnet {

struct RuntimeInfo {
  std::string libtorch;        // "1.13.0"
  std::string blas;            // "OpenBLAS 0.3.21 DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64", or the library's file
  std::string blas_library;    // the shared object that provides sgemm_, "unknown" when none is found
  int64_t blas_threads = 0;    // OpenBLAS's thread count; 0 when not OpenBLAS
  int64_t torch_threads = 0;   // torch::get_num_threads()
};

RuntimeInfo runtime_info();

// The devices this binary can compute on: "cpu; cuda: not built in", "cpu; cuda: 2 devices",
// "cpu; cuda: built in, no device visible".
std::string device_support();

}  // namespace seqmatchnet
