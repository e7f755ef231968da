#pragma once
// Writing files whole or not at all: a crash, a kill or a full disk never leaves a half-written
// file behind, and never destroys the previous version.
//
// Every writer here puts the bytes into a temporary file beside the target (the same folder, so
// that the final rename is atomic), flushes it to the disk with fsync (a full disk or an
// exceeded quota often shows only then, or at close), and renames it onto the target. When
// anything fails, the temporary is removed, the target keeps its previous contents, and a
// UserError says "<path>: cannot write: <the system's reason>", e.g. "No space left on device".

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

// Writes what `write` puts into `out` to `path`. `out` never turns bad on a failed write: the
// first system error is remembered, later bytes are dropped, and the error is thrown once
// `write` returns. That keeps writers that react badly to a failing stream (LibTorch's
// serialiser throws from a destructor while unwinding, which ends the process in
// std::terminate) on their ordinary path. An exception thrown by `write` itself removes the
// temporary and propagates.
void write_stream_atomically(const std::string& path, const std::function<void(std::ostream& out)>& write);

// For libraries that insist on opening the file by name (HDF5): calls write(temporary_path),
// which must report its own failures by throwing, then flushes the temporary to the disk and
// renames it onto `path`. If `write` throws, the temporary is removed and the exception propagates.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

// Writes `text` to `path` atomically.
void write_text_file(const std::string& path, const std::string& text);

// Writes `size` bytes at `data` (an encoded image, say) to `path` atomically.
void write_bytes_file(const std::string& path, const unsigned char* data, size_t size);

// The error of a failed write: "<path>: cannot write: <strerror(error_number)>".
UserError write_error(const std::string& path, int error_number);

}  // namespace seqmatchnet
