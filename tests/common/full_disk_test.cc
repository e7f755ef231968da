// Every writer of output files on a disk that fills up (a small tmpfs): one UserError naming the
// file and the system's reason, no temporary left behind, and the previous version of the file
// untouched. Skipped where mounting a tmpfs is refused (not root, or a container without
// CAP_SYS_ADMIN).

#include <gtest/gtest.h>

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/log_file.h"
#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/plot/line_plot.h"
#include "tests/support/test_support.h"
#include "tests/support/tmpfs_mount.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::error_of;
using test::read_file;

constexpr const char* kNoSpace = "No space left on device";

class FullDiskTest : public test::TempFolderTest {
 protected:
  FullDiskTest() : TempFolderTest("seqmatchnet_full_disk_") {}
  void SetUp() override {
    TempFolderTest::SetUp();
    disk_ = std::make_unique<test::TmpfsMount>(dir() / "disk", 1 << 20);
    if (!disk_->mounted()) GTEST_SKIP() << disk_->refusal();
  }
  void TearDown() override {
    disk_.reset();  // unmounts before the folder is removed
    TempFolderTest::TearDown();
  }

  std::string on_disk(const std::string& name) const { return (disk_->path() / name).string(); }

  // The names on the disk other than the filler, e.g. to find temporaries left behind.
  std::vector<std::string> files_on_disk() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::recursive_directory_iterator(disk_->path())) {
      if (entry.path().filename() != "filler") names.push_back(entry.path().filename().string());
    }
    return names;
  }

  std::unique_ptr<test::TmpfsMount> disk_;
};

TEST_F(FullDiskTest, TextFileNamesTheFileAndTheReasonAndKeepsThePreviousVersion) {
  const std::string target = on_disk("metrics.json");
  write_text_file(target, "previous\n");
  disk_->fill_leaving(0);
  const std::string message = error_of([&] { write_text_file(target, std::string(64 * 1024, 'x')); });
  EXPECT_EQ(message, target + ": cannot write: " + kNoSpace);
  EXPECT_EQ(read_file(target), "previous\n");
  EXPECT_EQ(files_on_disk(), std::vector<std::string>{"metrics.json"});
}

TEST_F(FullDiskTest, StreamStaysGoodWhenTheDiskFillsHalfway) {
  // Writers such as LibTorch's serialiser must run to their end undisturbed; the failure is
  // reported once they return.
  const std::string target = on_disk("big.bin");
  disk_->fill_leaving(16 * 1024);
  const std::string chunk(4096, 'y');
  int written_while_good = 0;
  const std::string message = error_of([&] {
    write_stream_atomically(target, [&](std::ostream& out) {
      for (int i = 0; i < 256; ++i) {  // 1 MiB, far beyond the 16 KiB left
        out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        if (out.good()) ++written_while_good;
      }
    });
  });
  EXPECT_EQ(written_while_good, 256);
  EXPECT_EQ(message, target + ": cannot write: " + kNoSpace);
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(files_on_disk().empty());
}

TEST_F(FullDiskTest, ReadOnlyFileSystemGivesItsReason) {
  test::TmpfsMount read_only(dir() / "read_only", 1 << 20, /*read_only=*/true);
  ASSERT_TRUE(read_only.mounted()) << read_only.refusal();
  const std::string target = (read_only.path() / "config.yaml").string();
  EXPECT_EQ(error_of([&] { write_text_file(target, "a: 1\n"); }), target + ": cannot write: Read-only file system");
}

TEST_F(FullDiskTest, NpyMatchOutput) {
  const std::string target = on_disk("distances.npy");
  disk_->fill_leaving(0);
  EXPECT_EQ(error_of([&] { write_npy(target, Matrix<float>(200, 200, 0.5f)); }),
            target + ": cannot write: " + kNoSpace);
  EXPECT_TRUE(files_on_disk().empty());
}

TEST_F(FullDiskTest, Hdf5MatchOutput) {
  const std::string target = on_disk("distances.h5") + ":/d";
  disk_->fill_leaving(0);
  EXPECT_EQ(error_of([&] { write_matrix(target, Matrix<float>(200, 200, 0.5f)); }),
            target + ": cannot write: " + kNoSpace);
  EXPECT_TRUE(files_on_disk().empty());
}

TEST_F(FullDiskTest, Figure) {
  plot::Series series{"recall", {}, {}};
  for (int n = 1; n <= 100; ++n) {
    series.x.push_back(n);
    series.y.push_back(1.0 - 1.0 / n);
  }
  for (const char* name : {"recall.png", "recall.svg"}) {
    const std::string target = on_disk(name);
    disk_->fill_leaving(0);
    EXPECT_EQ(error_of([&] { plot::write_line_plot(target, {series}); }), target + ": cannot write: " + kNoSpace);
    EXPECT_TRUE(files_on_disk().empty());
    fs::remove(disk_->path() / "filler");
    plot::write_line_plot(target, {series});  // and the same figure is fine with space
    EXPECT_GT(fs::file_size(target), 1000u) << target;
    fs::remove(target);
  }
}

TEST_F(FullDiskTest, LogFileWarnsOnceAndTheRunCarriesOn) {
  spdlog::logger logger("full_disk_test", open_log_file(on_disk("log.txt")));
  logger.info("before");
  disk_->fill_leaving(0);
  testing::internal::CaptureStderr();
  for (int i = 0; i < 2000; ++i) logger.info("a line that no longer fits on the disk, number {}", i);  // > a page
  const std::string warnings = testing::internal::GetCapturedStderr();
  EXPECT_EQ(warnings, "seqmatchnet: warning: " + on_disk("log.txt") + ": cannot write: " + kNoSpace +
                          "; the log continues on the console only\n");
  EXPECT_TRUE(contains(read_file(on_disk("log.txt")), "before"));
}

}  // namespace
}  // namespace seqmatchnet
