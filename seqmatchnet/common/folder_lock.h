#pragma once
// One process at a time in a folder: an exclusive flock(2) on <folder>/.lock.
//
// The lock file holds who took it (pid, host, when, command line), so that a process that is
// refused can say who is in the way. The kernel releases a flock when its holder ends, however
// it ends (kill -9 and crashes included), so there are no stale locks to clean up by hand. The
// file itself is never removed: removing it would let one process lock the old file while
// another creates and locks a new one, both believing they are alone.

#include <string>

namespace seqmatchnet {

class FolderLock {
 public:
  // The name of the lock file in a locked folder.
  static constexpr const char* kFileName = ".lock";

  // Locks `folder` (which must exist) for this process, creating the lock file when needed, and
  // records this process in it. UserError when another process holds it:
  // "<folder>: in use by pid P on HOST since TIME (COMMAND); wait for it to end or stop it".
  explicit FolderLock(const std::string& folder);
  ~FolderLock();
  FolderLock(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock& operator=(FolderLock&&) = delete;

  // Throws the same UserError as the constructor when another process holds `folder`'s lock;
  // otherwise returns, having changed nothing (no folder or lock file is created). For commands
  // that check before their long work and lock only when they start writing.
  static void check_not_held(const std::string& folder);

 private:
  int fd_ = -1;
};

}  // namespace seqmatchnet
