#pragma once
// Process-wide memory allocator settings for large tensors.
//
// glibc serves big blocks (here: every distance-matrix block) with mmap and unmaps them on free,
// so each new tensor of the same size is faulted in page by page again. Where page faults are
// costly (virtual machines) that can make a copy of a large matrix many times slower than the
// copy itself (`seqmatchnet bench` shows the effect on the aggregation rows). Keeping freed blocks in the
// heap makes them reusable without faults; the price is that the process keeps its peak heap.

namespace seqmatchnet {

// Serves all allocations from the heap and never trims it. Call once, early in main().
void keep_freed_memory_for_reuse();

// Gives the heap's free memory back to the system (malloc_trim), for when a command has
// allocated all it will: the kernel then hands those pages, which the VM already backs, to
// whatever comes next (above all the page cache of a large output file) instead of fresh ones,
// each of which costs the VM a first touch. Writing match's 256 MB matrix after releasing its
// 262 MB of inputs took 0.11-0.23 s instead of 0.55-0.77 s.
void release_free_memory();

}  // namespace seqmatchnet
