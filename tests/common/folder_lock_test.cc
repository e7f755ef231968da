// FolderLock: one holder at a time, a refusal that names the holder, and release when the holder
// ends, even by kill -9.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>

#include "seqmatchnet/common/folder_lock.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using test::contains;
using test::error_of;

class FolderLockTest : public test::TempFolderTest {
 protected:
  FolderLockTest() : TempFolderTest("seqmatchnet_folder_lock_") {}
};

TEST_F(FolderLockTest, SecondHolderIsRefusedWithTheFirstOnesPidAndStart) {
  const std::string folder = dir().string();
  std::optional<FolderLock> first(std::in_place, folder);
  // flock belongs to an open file, so a second open in this very process conflicts like another process.
  const std::string message = error_of([&] { FolderLock second(folder); });
  EXPECT_TRUE(contains(message, folder + ": in use by pid " + std::to_string(::getpid()) + " on "));
  EXPECT_TRUE(contains(message, " since 20"));  // the date it took the folder
  EXPECT_TRUE(contains(message, "seqmatchnet_core_tests"));  // its command line
  EXPECT_TRUE(contains(message, "wait for it to end or stop it"));
  EXPECT_EQ(error_of([&] { FolderLock::check_not_held(folder); }), message);
  first.reset();
  FolderLock::check_not_held(folder);
  FolderLock again(folder);  // free once the holder let go
}

TEST_F(FolderLockTest, CheckingAnUnlockedFolderCreatesNothing) {
  FolderLock::check_not_held(dir().string());
  EXPECT_EQ(files_in_dir(), 0u);
  FolderLock::check_not_held((dir() / "absent").string());
  EXPECT_EQ(files_in_dir(), 0u);
}

TEST_F(FolderLockTest, ReleasedWhenTheHolderIsKilled) {
  const std::string folder = dir().string();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::alarm(60);  // ends by itself should the test die before killing it
    try {
      FolderLock lock(folder);
      const char byte = 1;
      if (::write(ready[1], &byte, 1) != 1) ::_exit(1);
      for (;;) ::pause();
    } catch (...) {
      ::_exit(1);  // never back into the test runner in the child
    }
  }
  ::close(ready[1]);
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1) << "the child did not take the lock";
  ::close(ready[0]);
  EXPECT_TRUE(contains(error_of([&] { FolderLock::check_not_held(folder); }), "pid " + std::to_string(child)));
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status));
  FolderLock mine(folder);  // the kernel released the killed holder's lock
  EXPECT_TRUE(std::filesystem::exists(dir() / FolderLock::kFileName));
}

}  // namespace
}  // namespace seqmatchnet
