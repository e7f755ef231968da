#pragma once
// The run's log file (log.txt): each log line is appended as it is logged, one write(2) each, so
// a killed run keeps every line it logged. When the file cannot be written (a full disk), the
// failure is said once on stderr and the log continues on the console only: losing the log is no
// reason to stop a run, and the run's next real output (a checkpoint) reports the disk anyway.

#include <memory>
#include <string>

#include <spdlog/sinks/sink.h>

namespace seqmatchnet {

// A sink appending to `path` (created when missing). UserError naming the file when it cannot be
// opened.
std::shared_ptr<spdlog::sinks::sink> open_log_file(const std::string& path);

}  // namespace seqmatchnet
