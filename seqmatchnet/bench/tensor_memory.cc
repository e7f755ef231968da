#include "seqmatchnet/bench/tensor_memory.h"

#include <atomic>

#include <c10/core/CPUAllocator.h>
#include <c10/core/alignment.h>
#include <c10/core/impl/alloc_cpu.h>

namespace seqmatchnet {

namespace {

std::atomic<size_t> g_now{0};
std::atomic<size_t> g_peak{0};

// Each block carries its size in a header of one alignment unit, so that the deleter needs only
// the data pointer: LibTorch's raw_allocate requires context == data and a raw deleter.
constexpr size_t kHeader = c10::gAlignment;

void release(void* data) {
  if (data == nullptr) return;
  char* base = static_cast<char*>(data) - kHeader;
  g_now.fetch_sub(*reinterpret_cast<size_t*>(base));
  c10::free_cpu(base);
}

class CountingAllocator final : public c10::Allocator {
 public:
  c10::DataPtr allocate(size_t n) const override {
    char* base = static_cast<char*>(c10::alloc_cpu(n + kHeader));
    *reinterpret_cast<size_t*>(base) = n;
    const size_t now = g_now.fetch_add(n) + n;
    size_t peak = g_peak.load();
    while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
    }
    void* data = base + kHeader;
    return {data, data, &release, c10::Device(c10::DeviceType::CPU)};
  }
  c10::DeleterFnPtr raw_deleter() const override { return &release; }
};

}  // namespace

void track_tensor_memory() {
  static CountingAllocator counting;
  static const bool installed = [] {
    c10::SetCPUAllocator(&counting, /*priority=*/1);  // above the default's registration
    return true;
  }();
  (void)installed;
}

size_t tensor_bytes_now() { return g_now.load(); }
size_t tensor_bytes_peak() { return g_peak.load(); }
void reset_tensor_peak() { g_peak.store(g_now.load()); }

}  // namespace seqmatchnet
