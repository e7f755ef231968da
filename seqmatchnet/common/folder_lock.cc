#include "seqmatchnet/common/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

std::string lock_path(const std::string& folder) {
  return (std::filesystem::path(folder) / FolderLock::kFileName).string();
}

// This process's command line, argv[0] shortened to its file name, cut to keep the refusal one
// readable line.
std::string command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string command;
  std::istringstream args(raw);
  for (std::string arg; std::getline(args, arg, '\0');) {
    if (command.empty()) arg = std::filesystem::path(arg).filename().string();
    command += (command.empty() ? "" : " ") + arg;
  }
  constexpr size_t kMaxLength = 200;
  if (command.size() > kMaxLength) command = command.substr(0, kMaxLength) + "...";
  return command.empty() ? "unknown" : command;
}

std::string now_text() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &local);
  return text;
}

// What the lock file records: one "key value" line each.
std::string holder_record() {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  return "pid " + std::to_string(::getpid()) + "\nhost " + host + "\nsince " + now_text() + "\ncommand " +
         command_line() + "\n";
}

// "pid P on HOST since TIME (COMMAND)" from the record in the lock file open as `fd`.
std::string describe_holder(int fd) {
  std::string record;
  char buffer[1024];
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, at);
    if (n <= 0) break;
    record.append(buffer, static_cast<size_t>(n));
    at += n;
  }
  std::map<std::string, std::string> fields;
  std::istringstream lines(record);
  for (std::string line; std::getline(lines, line);) {
    const size_t space = line.find(' ');
    if (space != std::string::npos) fields[line.substr(0, space)] = line.substr(space + 1);
  }
  // The holder writes its record just after taking the lock: it may not be there yet.
  if (fields.count("pid") == 0) return "another process (starting just now)";
  std::string who = "pid " + fields["pid"];
  if (fields.count("host")) who += " on " + fields["host"];
  if (fields.count("since")) who += " since " + fields["since"];
  if (fields.count("command")) who += " (" + fields["command"] + ")";
  return who;
}

// Takes the lock without waiting: false when another open file holds it. Other failures (a
// file system without locks) close `fd` and throw.
bool try_lock(int fd, const std::string& folder) {
  while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    if (errno == EWOULDBLOCK) return false;
    const int error = errno;
    ::close(fd);
    throw UserError(lock_path(folder) + ": cannot lock (" + std::strerror(error) + ")");
  }
  return true;
}

// Closes `fd` and throws the refusal naming the holder of the lock it could not take.
[[noreturn]] void refuse(int fd, const std::string& folder) {
  const std::string holder = describe_holder(fd);
  ::close(fd);
  throw UserError(folder + ": in use by " + holder + "; wait for it to end or stop it");
}

}  // namespace

FolderLock::FolderLock(const std::string& folder) {
  const std::string path = lock_path(folder);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int error = errno;
    throw UserError(path + ": cannot create the lock file (" + std::strerror(error) + ")");
  }
  if (!try_lock(fd_, folder)) refuse(fd_, folder);  // both close fd_ when they throw
  // The record only explains a refusal to others: failing to write it (a full disk) must not
  // stop the run here; its first real output reports the disk.
  const std::string record = holder_record();
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(fd_, record.data(), record.size(), 0);
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

void FolderLock::check_not_held(const std::string& folder) {
  const int fd = ::open(lock_path(folder).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;  // never locked (or unreadable: taking the lock will say so)
  if (!try_lock(fd, folder)) refuse(fd, folder);
  ::close(fd);  // releases the probe's lock
}

}  // namespace seqmatchnet
