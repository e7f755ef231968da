// The `seqmatchnet` command: sets the OpenMP wait policy, then runs the program proper
// (seqmatchnet-engine, next to this file).
//
// Why a separate process image: libgomp reads OMP_WAIT_POLICY once, when it is loaded, and it
// is loaded with LibTorch, before main() of any program linked with it. Under the default
// policy, idle OpenMP threads spin after every parallel region and take the two cores from
// OpenBLAS's own threads during the matrix products that follow; perf showed ~56% of cycles in
// that spin-wait during training, and PASSIVE cut a Nordland-64x32 epoch from 10.5 s to 7.1 s.
// This launcher links nothing heavy, so it costs about a millisecond. A policy the user has set
// is left as it is.
//
// It also turns on glibc's transparent-huge-page support in malloc (the tunable
// glibc.malloc.hugetlb=1, glibc >= 2.35; also read only at start-up). Large tensors then fault in
// 2 MiB at a time instead of 4 KiB: `match` on 8000 x 8000 frames of 4096-D went from 172 000
// page faults to 11 000, and on this project's VMs each fault is expensive (common/allocator.h).
// Where THP is off, or glibc is older, the tunable does nothing. A hugetlb setting the user has
// made in GLIBC_TUNABLES is left as it is.
//
// And it bounds oneDNN's primitive cache, read once as well (main() says why).

#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

void enable_malloc_huge_pages() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  if (current.find("glibc.malloc.hugetlb") != std::string::npos) return;
  const std::string setting = "glibc.malloc.hugetlb=1";
  setenv("GLIBC_TUNABLES", (current.empty() ? setting : current + ":" + setting).c_str(), /*overwrite=*/1);
}

}  // namespace

int main(int /*argc*/, char** argv) {
  setenv("OMP_WAIT_POLICY", "PASSIVE", /*overwrite=*/0);
  // oneDNN (inside LibTorch) caches one primitive per convolution shape, up to 1024, each with
  // its scratch memory; an image model's steps see a new shape whenever their count of distinct
  // frames changes, so the cache grew by ~0.4 GB an epoch (a 64x32 CNN peaked at 6.3 GB after 5
  // Nordland epochs). A few entries keep the reuse that matters (mining and validation chunks of
  // one size) at the same speed: 3 epochs on 200 frames took 1:32 either way, peaking at 0.79 GB
  // instead of 1.80 GB. Read once, when oneDNN first creates a primitive; a user's value stays.
  setenv("ONEDNN_PRIMITIVE_CACHE_CAPACITY", "8", /*overwrite=*/0);
  enable_malloc_huge_pages();
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  std::string engine = "seqmatchnet-engine";
  if (n > 0) {
    self[n] = '\0';
    std::string dir(self);
    dir.resize(dir.rfind('/') + 1);
    engine = dir + engine;
  }
  execv(engine.c_str(), argv);
  std::fprintf(stderr, "seqmatchnet: error: %s: cannot run it (%s); build it with scripts/build.sh\n", engine.c_str(),
               std::strerror(errno));
  return 2;
}
