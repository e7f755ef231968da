#pragma once
// Where and how a run was started: the command line, the working folder, the machine.

#include <cstdint>
#include <string>
#include <vector>

namespace seqmatchnet {

// Called once by main(): the command line as the user typed it (argv[0] included).
void set_command_line(int argc, const char* const* argv);
// The command line set_command_line stored; empty when it was never called (tests).
const std::vector<std::string>& command_line();

struct HostInfo {
  std::string hostname;
  std::string os;              // "Linux 6.1.0-18-amd64 x86_64" (uname)
  std::string cpu;             // /proc/cpuinfo "model name", "unknown" when absent
  int64_t cores = 0;           // hardware threads the OS reports
  uint64_t memory_bytes = 0;   // physical memory
  std::string working_directory;
};

HostInfo host_info();

// The current time as ISO 8601 UTC, "2024-05-01T12:00:00Z".
std::string now_utc();

}  // namespace seqmatchnet
