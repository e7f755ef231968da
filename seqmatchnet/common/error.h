#pragma once
// Errors a user can cause (bad file, bad config, bad option) and how they surface.
//
// Everything user-facing throws UserError with one line that names the file or config key and
// what was expected. The command line catches it, prints the line and exits with code 2; no
// stack trace, no abort. Programming errors stay ordinary exceptions / assertions.

#include <stdexcept>
#include <string>

namespace seqmatchnet {

class UserError : public std::runtime_error {
 public:
  explicit UserError(const std::string& message) : std::runtime_error(message) {}
};

// Exit code of the command line for a UserError.
inline constexpr int kUserErrorExitCode = 2;

// Exit code of a command that a SIGTERM or SIGINT stopped after saving its state (128 + 15, what
// a shell reports for a process ended by SIGTERM, so schedulers and scripts see a preemption).
inline constexpr int kInterruptedExitCode = 143;

}  // namespace seqmatchnet
