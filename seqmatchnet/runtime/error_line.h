#pragma once
// The first line of an exception's message, for the one-line errors a user sees: LibTorch's
// messages go on with backtraces or TorchScript source, which say nothing to someone holding a
// damaged file or a model that does not run.

#include <cstddef>
#include <exception>
#include <string>

namespace seqmatchnet {

// e.what() up to its first newline (a c10::Error's message without its backtrace), cut to at
// most `max_chars` characters ("..." ending a cut line).
std::string first_error_line(const std::exception& e, size_t max_chars = 160);

}  // namespace seqmatchnet
