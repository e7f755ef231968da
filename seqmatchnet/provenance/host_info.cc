#include "seqmatchnet/provenance/host_info.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <filesystem>
#include <fstream>
#include <thread>

#include "seqmatchnet/provenance/file_hasher.h"

namespace seqmatchnet {

namespace {

std::vector<std::string>& stored_command_line() {
  static std::vector<std::string> args;
  return args;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const size_t begin = line.find_first_not_of(" \t", colon + 1);
    return begin == std::string::npos ? "unknown" : line.substr(begin);
  }
  return "unknown";
}

}  // namespace

void set_command_line(int argc, const char* const* argv) {
  stored_command_line().assign(argv, argv + argc);
}

const std::vector<std::string>& command_line() { return stored_command_line(); }

HostInfo host_info() {
  HostInfo h;
  char name[HOST_NAME_MAX + 1] = {};
  h.hostname = ::gethostname(name, sizeof(name) - 1) == 0 ? name : "unknown";
  struct utsname u {};
  if (::uname(&u) == 0) h.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  h.cpu = cpu_model();
  h.cores = static_cast<int64_t>(std::thread::hardware_concurrency());
  const long pages = ::sysconf(_SC_PHYS_PAGES), page_size = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page_size > 0) h.memory_bytes = static_cast<uint64_t>(pages) * static_cast<uint64_t>(page_size);
  std::error_code ec;
  h.working_directory = std::filesystem::current_path(ec).string();
  return h;
}

std::string now_utc() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch());
  return iso8601_utc(ns.count());
}

}  // namespace seqmatchnet
