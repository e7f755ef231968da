#pragma once
// A small tmpfs mounted for one test: a disk that can be filled up, so that writes fail with
// ENOSPC as on a real full disk (or, mounted read-only, with EROFS). Header-only and without
// LibTorch, for both test executables.
//
// Mounting needs root with CAP_SYS_ADMIN (a container may refuse it even to root); a test checks
// mounted() and skips with refusal() as the reason.

#include <sys/mount.h>
#include <sys/statvfs.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace seqmatchnet {
namespace test {

class TmpfsMount {
 public:
  // Mounts a tmpfs of `bytes` at `at` (created when missing).
  TmpfsMount(std::filesystem::path at, size_t bytes, bool read_only = false) : at_(std::move(at)) {
    std::filesystem::create_directories(at_);
    const std::string options = "size=" + std::to_string(bytes);
    const unsigned long flags = MS_NOSUID | MS_NODEV | (read_only ? MS_RDONLY : 0);
    if (::mount("tmpfs", at_.c_str(), "tmpfs", flags, options.c_str()) == 0) {
      mounted_ = true;
    } else {
      refusal_ = "mounting a tmpfs needs root with CAP_SYS_ADMIN (mount: " + std::string(std::strerror(errno)) + ")";
    }
  }
  // Unmounts, lazily, so that a file a failed test left open cannot keep the mount alive.
  ~TmpfsMount() {
    if (mounted_) ::umount2(at_.c_str(), MNT_DETACH);
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& refusal() const { return refusal_; }
  const std::filesystem::path& path() const { return at_; }

  // Bytes still free for files.
  size_t free_bytes() const {
    struct statvfs s {};
    if (::statvfs(at_.c_str(), &s) != 0) return 0;
    return static_cast<size_t>(s.f_bavail) * s.f_frsize;
  }

  // Writes a filler file until at most `leave` bytes are free (0: the disk is full).
  void fill_leaving(size_t leave) const {
    const int fd = ::open((at_ / "filler").c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) return;
    const std::vector<char> zeros(4096, 0);
    for (size_t free = free_bytes(); free > leave; free = free_bytes()) {
      const size_t n = std::min(zeros.size(), free - leave);
      if (::write(fd, zeros.data(), n) <= 0) break;  // full
    }
    ::close(fd);
  }

 private:
  std::filesystem::path at_;
  bool mounted_ = false;
  std::string refusal_;
};

}  // namespace test
}  // namespace seqmatchnet
