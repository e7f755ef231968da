// The zip check in front of LibTorch's loader: sound archives pass (zip64 too), a flipped
// byte in an entry is a CRC-32 mismatch naming it, and a truncated, garbage or inconsistent
// container is a problem in words, never a crash.

#include <gtest/gtest.h>
#include <zlib.h>

#include <string>
#include <utility>
#include <vector>

#include "seqmatchnet/common/zip_check.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

void put(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

// A stored (uncompressed) zip of `entries`, as LibTorch writes them; with `zip64`, sizes and
// offsets live in zip64 extra fields and a zip64 end-of-directory record.
std::string make_zip(const std::vector<std::pair<std::string, std::string>>& entries, bool zip64 = false) {
  std::string out, directory;
  for (const auto& [name, data] : entries) {
    const uint32_t crc = static_cast<uint32_t>(::crc32(0, reinterpret_cast<const Bytef*>(data.data()), data.size()));
    const uint64_t offset = out.size();
    put(out, 0x04034b50, 4);
    put(out, 20, 2), put(out, 0, 2), put(out, 0, 2), put(out, 0, 4), put(out, crc, 4);
    put(out, data.size(), 4), put(out, data.size(), 4), put(out, name.size(), 2), put(out, 0, 2);
    out += name + data;
    std::string extra;
    if (zip64) {
      put(extra, 1, 2), put(extra, 24, 2), put(extra, data.size(), 8), put(extra, data.size(), 8), put(extra, offset, 8);
    }
    put(directory, 0x02014b50, 4);
    put(directory, 45, 2), put(directory, 20, 2), put(directory, 0, 2), put(directory, 0, 2), put(directory, 0, 4);
    put(directory, crc, 4);
    const uint64_t size32 = zip64 ? 0xFFFFFFFFu : data.size();
    put(directory, size32, 4), put(directory, size32, 4), put(directory, name.size(), 2), put(directory, extra.size(), 2);
    put(directory, 0, 2), put(directory, 0, 2), put(directory, 0, 2), put(directory, 0, 4);
    put(directory, zip64 ? 0xFFFFFFFFu : offset, 4);
    directory += name + extra;
  }
  const uint64_t directory_at = out.size();
  out += directory;
  if (zip64) {
    const uint64_t record_at = out.size();
    put(out, 0x06064b50, 4), put(out, 44, 8), put(out, 45, 2), put(out, 45, 2), put(out, 0, 4), put(out, 0, 4);
    put(out, entries.size(), 8), put(out, entries.size(), 8), put(out, directory.size(), 8), put(out, directory_at, 8);
    put(out, 0x07064b50, 4), put(out, 0, 4), put(out, record_at, 8), put(out, 1, 4);
  }
  put(out, 0x06054b50, 4), put(out, 0, 2), put(out, 0, 2);
  put(out, zip64 ? 0xFFFF : entries.size(), 2), put(out, zip64 ? 0xFFFF : entries.size(), 2);
  put(out, zip64 ? 0xFFFFFFFFu : directory.size(), 4), put(out, zip64 ? 0xFFFFFFFFu : directory_at, 4), put(out, 0, 2);
  return out;
}

class ZipCheckTest : public test::TempFolderTest {
 protected:
  ZipCheckTest() : TempFolderTest("seqmatchnet_zip_") {}
  const std::vector<std::pair<std::string, std::string>> entries = {
      {"archive/data.pkl", "pickled object graph"}, {"archive/data/0", std::string(1000, '\x11')}, {"archive/version", "3\n"}};
};

TEST_F(ZipCheckTest, SoundArchivesPass) {
  for (const bool zip64 : {false, true}) {
    const ZipScan scan = scan_zip(write_file("ok.pt", make_zip(entries, zip64)));
    EXPECT_EQ(scan.problem, "") << "zip64 " << zip64;
    EXPECT_EQ(scan.entries, 3);
    EXPECT_TRUE(scan.crc_mismatches.empty());
  }
}

TEST_F(ZipCheckTest, FlippedByteIsACrcMismatchOfItsEntry) {
  std::string zip = make_zip(entries);
  zip[zip.find(std::string(1000, '\x11')) + 500] ^= 1;
  const std::string tensor = write_file("tensor.pt", zip);
  EXPECT_EQ(scan_zip(tensor).crc_mismatches, std::vector<std::string>{"archive/data/0"});
  // Tensor bytes are left to the caller's checksums (which name the tensor) ...
  EXPECT_EQ(require_sound_zip(tensor, "a test file"), std::vector<std::string>{"archive/data/0"});
  // ... anything else is refused here.
  zip = make_zip(entries);
  zip[zip.find("object graph")] ^= 1;
  const std::string pickle = write_file("pickle.pt", zip);
  EXPECT_EQ(test::error_of([&] { require_sound_zip(pickle, "a test file"); }),
            pickle + ": damaged: archive/data.pkl fails its CRC-32 check");
}

TEST_F(ZipCheckTest, BrokenContainersAreProblemsInWords) {
  const std::string zip = make_zip(entries);
  EXPECT_TRUE(test::contains(scan_zip(write_file("half.pt", zip.substr(0, zip.size() / 2))).problem,
                             "no zip end-of-central-directory record"));
  EXPECT_TRUE(test::contains(scan_zip(write_file("empty.pt", "")).problem, "too short"));
  EXPECT_TRUE(test::contains(scan_zip(write_file("noise.pt", std::string(3000, '\x42'))).problem, "no zip end"));
  std::string renamed = zip;
  renamed[renamed.rfind("archive/version") + 9] = 'X';  // the central directory's name only
  EXPECT_TRUE(test::contains(scan_zip(write_file("renamed.pt", renamed)).problem, "names another file"));
  std::string cut = zip;
  cut.erase(cut.find("3\n"), 2);  // an entry's bytes missing: everything after shifts
  EXPECT_FALSE(scan_zip(write_file("cut.pt", cut)).problem.empty());
  EXPECT_TRUE(test::contains(test::error_of([&] { require_sound_zip(path("half.pt"), "a test file"); }),
                             "half.pt: not a test file, or damaged (no zip end-of-central-directory record"));
}

TEST(ZipCheck, TensorDataEntries) {
  EXPECT_TRUE(is_tensor_data_entry("archive/data/0"));
  EXPECT_TRUE(is_tensor_data_entry("best/data/123"));
  EXPECT_FALSE(is_tensor_data_entry("archive/data.pkl"));
  EXPECT_FALSE(is_tensor_data_entry("archive/code/__torch__.py"));
  EXPECT_FALSE(is_tensor_data_entry("archive/data/0x"));
}

}  // namespace
}  // namespace seqmatchnet
