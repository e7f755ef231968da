#pragma once
// Bytes held by CPU tensors, for the benchmark's peak-memory figures.
//
// The process's peak RSS says little about one computation: the heap keeps freed memory for
// reuse (common/allocator.h), so a row can run in memory an earlier row left behind. Counting
// the bytes LibTorch's CPU allocator hands out and takes back gives the peak of the tensors a
// computation holds at once, which is what "peak memory of that computation" means here. It
// does not see heap fragmentation or memory allocated outside tensors.

#include <cstddef>

namespace seqmatchnet {

// Installs the counting allocator in front of LibTorch's default CPU allocator (idempotent).
// Tensors allocated before the call are not counted.
void track_tensor_memory();

// Bytes of CPU tensor memory allocated now (since track_tensor_memory()).
size_t tensor_bytes_now();

// Peak of tensor_bytes_now() since the last reset_tensor_peak().
size_t tensor_bytes_peak();
void reset_tensor_peak();

}  // namespace seqmatchnet
