#include "seqmatchnet/common/allocator.h"

#include <malloc.h>

namespace seqmatchnet {

void keep_freed_memory_for_reuse() {
  mallopt(M_MMAP_MAX, 0);             // no mmap'ed blocks: freed memory stays in the heap
  mallopt(M_TRIM_THRESHOLD, -1);      // never give the heap's top back to the system
  mallopt(M_TOP_PAD, 64 << 20);       // grow the heap in 64 MiB steps rather than page by page
}

void release_free_memory() { malloc_trim(0); }

}  // namespace seqmatchnet
