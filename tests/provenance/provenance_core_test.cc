// SHA-256 (known digests), the cached file hasher, and what the binary knows about its build.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/provenance/build_info.h"
#include "seqmatchnet/provenance/file_hasher.h"
#include "seqmatchnet/provenance/host_info.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

namespace fs = std::filesystem;

// FIPS 180-2 test vectors.
TEST(Sha256, KnownDigests) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsOneShot) {
  const std::string text(100003, 'x');
  Sha256 h;
  for (size_t at = 0; at < text.size(); at += 4097) h.update(std::string_view(text).substr(at, 4097));
  EXPECT_EQ(h.hex_digest(), sha256_hex(text));
}

class FileHasherTest : public test::TempFolderTest {
 protected:
  FileHasherTest() : TempFolderTest("seqmatchnet_hasher_") {}
};

TEST_F(FileHasherTest, FileDigestOfAKnownFile) {
  EXPECT_EQ(sha256_file(write_file("abc.txt", "abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Larger than one read block (4 MiB), so that blocks are chained.
  const std::string big(9u << 20, 'a');
  EXPECT_EQ(sha256_file(write_file("big.bin", big)), sha256_hex(big));
  const std::string message = test::error_of([&] { sha256_file(path("absent.bin")); });
  EXPECT_TRUE(test::contains(message, "absent.bin"));
}

TEST_F(FileHasherTest, CachesBySizeAndModificationTime) {
  const std::string file = write_file("data.bin", "abc");
  const std::string cache = path(".hash-cache.json");
  {
    FileHasher hasher(cache);
    const HashedFile h = hasher.hash(file);
    EXPECT_EQ(h.sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(h.bytes, 3u);
    EXPECT_TRUE(fs::path(h.path).is_absolute());
    EXPECT_TRUE(std::regex_match(h.modified, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)"))) << h.modified;
    hasher.save();
  }
  const nlohmann::json saved = nlohmann::json::parse(test::read_file(cache));
  EXPECT_EQ(saved["files"][fs::absolute(file).lexically_normal().string()]["sha256"],
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  {
    FileHasher again(cache);
    EXPECT_TRUE(again.hash(file).from_cache);
    EXPECT_EQ(again.stats().hashed, 0);
  }
  // Same size, new content and a new modification time: hashed again.
  write_file("data.bin", "xyz");
  const auto later = fs::last_write_time(file) + std::chrono::seconds(2);
  fs::last_write_time(file, later);
  FileHasher third(cache);
  const HashedFile h = third.hash(file);
  EXPECT_FALSE(h.from_cache);
  EXPECT_EQ(h.sha256, sha256_hex("xyz"));
  EXPECT_EQ(third.stats().hashed, 1);
  EXPECT_EQ(third.stats().bytes_hashed, 3u);
}

TEST_F(FileHasherTest, MissingFileIsAUserError) {
  FileHasher hasher("");
  EXPECT_TRUE(test::contains(test::error_of([&] { hasher.hash(path("nope.npy")); }), "nope.npy: input file not found"));
}

TEST_F(FileHasherTest, UnreadableCacheIsRebuilt) {
  const std::string cache = write_file(".hash-cache.json", "{not json");
  FileHasher hasher(cache);
  EXPECT_EQ(hasher.hash(write_file("a.txt", "abc")).sha256, sha256_hex("abc"));
  hasher.save();
  EXPECT_NO_THROW(nlohmann::json::parse(test::read_file(cache)));
}

TEST(BuildInfo, VersionAndCommit) {
  const BuildInfo& b = build_info();
  EXPECT_EQ(b.version, SEQMATCHNET_PROJECT_VERSION);
  EXPECT_TRUE(b.git_commit == "unknown" || std::regex_match(b.git_commit, std::regex("[0-9a-f]{40}"))) << b.git_commit;
  EXPECT_TRUE(b.git_tree == "clean" || b.git_tree == "dirty" || b.git_tree == "unknown") << b.git_tree;
  if (fs::exists(fs::path(SEQMATCHNET_SOURCE_DIR) / ".git")) {
    EXPECT_NE(b.git_commit, "unknown");
  }
  EXPECT_FALSE(b.compiler.empty());
  EXPECT_EQ(version_line().rfind(b.version + " (git ", 0), 0u) << version_line();
}

TEST(HostInfo, DescribesTheMachine) {
  const HostInfo h = host_info();
  EXPECT_FALSE(h.hostname.empty());
  EXPECT_GT(h.cores, 0);
  EXPECT_GT(h.memory_bytes, 0u);
  const char* argv[] = {"seqmatchnet", "train", "x.yaml"};
  set_command_line(3, argv);
  EXPECT_EQ(command_line(), (std::vector<std::string>{"seqmatchnet", "train", "x.yaml"}));
  EXPECT_EQ(iso8601_utc(0), "1970-01-01T00:00:00Z");
}

}  // namespace
}  // namespace seqmatchnet
