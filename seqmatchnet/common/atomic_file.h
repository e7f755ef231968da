#pragma once
// Writing files so that a crash or kill never leaves a half-written one behind.

#include <functional>
#include <string>

namespace seqmatchnet {

// Calls write(temporary_path), then renames the temporary file onto `path` (atomic on POSIX).
// The temporary name is `path` plus a unique suffix in the same folder. If `write` throws, the
// temporary file is removed and the exception propagates; `path` is untouched.
// Throws UserError when the folder does not exist or is not writable.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

// Writes `text` to `path` atomically.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace seqmatchnet
