#include "seqmatchnet/common/zip_check.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <regex>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

constexpr uint32_t kEndOfDirectory = 0x06054b50;
constexpr uint32_t kZip64EndOfDirectory = 0x06064b50;
constexpr uint32_t kZip64Locator = 0x07064b50;
constexpr uint32_t kDirectoryEntry = 0x02014b50;
constexpr uint32_t kLocalHeader = 0x04034b50;

uint64_t le(const unsigned char* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

// A read-only file read at offsets; `ok` false once any read falls outside it.
class File {
 public:
  explicit File(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    if (fd_ >= 0) size_ = static_cast<uint64_t>(std::max<off_t>(0, ::lseek(fd_, 0, SEEK_END)));
  }
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool opened() const { return fd_ >= 0; }
  uint64_t size() const { return size_; }

  // `n` bytes at `at`, or false when they are not all in the file.
  bool read(uint64_t at, uint64_t n, std::vector<unsigned char>& out) const {
    if (at > size_ || n > size_ - at) return false;
    out.resize(n);
    uint64_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out.data() + done, n - done, static_cast<off_t>(at + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      done += static_cast<uint64_t>(r);
    }
    return true;
  }

  // CRC-32 of `n` bytes at `at`, streamed in blocks.
  bool crc32_of(uint64_t at, uint64_t n, uint32_t& crc) const {
    if (at > size_ || n > size_ - at) return false;
    std::vector<unsigned char> block;
    uLong c = ::crc32(0L, Z_NULL, 0);
    for (uint64_t done = 0; done < n;) {
      const uint64_t chunk = std::min<uint64_t>(n - done, uint64_t{4} << 20);
      if (!read(at + done, chunk, block)) return false;
      c = ::crc32_z(c, block.data(), static_cast<z_size_t>(chunk));
      done += chunk;
    }
    crc = static_cast<uint32_t>(c);
    return true;
  }

 private:
  int fd_ = -1;
  uint64_t size_ = 0;
};

struct Directory {
  uint64_t entries = 0, offset = 0, size = 0;
};

// The end-of-central-directory record (and its zip64 form), or a problem.
std::string find_directory(const File& f, Directory& d) {
  const uint64_t tail = std::min<uint64_t>(f.size(), 22 + 65535);
  std::vector<unsigned char> b;
  if (tail < 22 || !f.read(f.size() - tail, tail, b)) return "too short for a zip file";
  int64_t eocd = -1;
  for (int64_t i = static_cast<int64_t>(tail) - 22; i >= 0; --i) {
    if (le(&b[i], 4) == kEndOfDirectory && i + 22 + le(&b[i + 20], 2) == tail) {
      eocd = i;
      break;
    }
  }
  if (eocd < 0) return "no zip end-of-central-directory record: truncated, or not a zip file";
  d.entries = le(&b[eocd + 10], 2);
  d.size = le(&b[eocd + 12], 4);
  d.offset = le(&b[eocd + 16], 4);
  const uint64_t eocd_at = f.size() - tail + static_cast<uint64_t>(eocd);
  std::vector<unsigned char> loc;
  if (eocd_at >= 20 && f.read(eocd_at - 20, 20, loc) && le(loc.data(), 4) == kZip64Locator) {
    std::vector<unsigned char> z;
    if (!f.read(le(&loc[8], 8), 56, z) || le(z.data(), 4) != kZip64EndOfDirectory) {
      return "the zip64 end-of-central-directory record is missing or out of place";
    }
    d.entries = le(&z[32], 8);
    d.size = le(&z[40], 8);
    d.offset = le(&z[48], 8);
  }
  if (d.offset > f.size() || d.size > f.size() - d.offset) return "the zip directory lies outside the file (truncated?)";
  return "";
}

struct Entry {
  std::string name;
  uint32_t crc = 0;
  uint16_t method = 0;
  uint64_t compressed = 0, uncompressed = 0, local_offset = 0;
};

// Sizes and offset of 0xFFFFFFFF live in the zip64 extra field (id 1), in this order.
bool apply_zip64_extra(const unsigned char* extra, uint64_t length, Entry& e) {
  for (uint64_t at = 0; at + 4 <= length;) {
    const uint64_t id = le(extra + at, 2), size = le(extra + at + 2, 2);
    if (at + 4 + size > length) return false;
    if (id == 1) {
      uint64_t field = at + 4;
      const auto take = [&](uint64_t& v) {
        if (v != 0xFFFFFFFFu) return true;
        if (field + 8 > at + 4 + size) return false;
        v = le(extra + field, 8);
        field += 8;
        return true;
      };
      return take(e.uncompressed) && take(e.compressed) && take(e.local_offset);
    }
    at += 4 + size;
  }
  return true;
}

std::string read_entries(const File& f, const Directory& d, std::vector<Entry>& entries) {
  std::vector<unsigned char> b;
  if (!f.read(d.offset, d.size, b)) return "cannot read the zip directory";
  uint64_t at = 0;
  for (uint64_t i = 0; i < d.entries; ++i) {
    if (at + 46 > b.size() || le(&b[at], 4) != kDirectoryEntry) return "the zip directory is damaged";
    Entry e;
    e.method = static_cast<uint16_t>(le(&b[at + 10], 2));
    e.crc = static_cast<uint32_t>(le(&b[at + 16], 4));
    e.compressed = le(&b[at + 20], 4);
    e.uncompressed = le(&b[at + 24], 4);
    const uint64_t name = le(&b[at + 28], 2), extra = le(&b[at + 30], 2), comment = le(&b[at + 32], 2);
    e.local_offset = le(&b[at + 42], 4);
    if (at + 46 + name + extra + comment > b.size()) return "the zip directory is damaged";
    e.name.assign(reinterpret_cast<const char*>(&b[at + 46]), name);
    if (!apply_zip64_extra(&b[at + 46 + name], extra, e)) return "the zip directory is damaged";
    entries.push_back(e);
    at += 46 + name + extra + comment;
  }
  if (at != b.size()) return "the zip directory's size disagrees with its entries";
  return "";
}

}  // namespace

ZipScan scan_zip(const std::string& path) {
  ZipScan scan;
  const File f(path);
  if (!f.opened()) {
    scan.problem = std::string("cannot open it: ") + std::strerror(errno);
    return scan;
  }
  Directory d;
  std::vector<Entry> entries;
  scan.problem = find_directory(f, d);
  if (scan.problem.empty()) scan.problem = read_entries(f, d, entries);
  if (!scan.problem.empty()) return scan;
  scan.entries = static_cast<int64_t>(entries.size());
  std::vector<unsigned char> local;
  for (const Entry& e : entries) {
    if (!f.read(e.local_offset, 30, local) || le(local.data(), 4) != kLocalHeader) {
      scan.problem = "the local header of zip entry " + e.name + " is missing or damaged";
      return scan;
    }
    const uint64_t name = le(&local[26], 2), extra = le(&local[28], 2);
    std::vector<unsigned char> local_name;
    if (!f.read(e.local_offset + 30, name, local_name) ||
        std::string(local_name.begin(), local_name.end()) != e.name) {
      scan.problem = "the local header of zip entry " + e.name + " names another file";
      return scan;
    }
    const uint64_t data = e.local_offset + 30 + name + extra;
    if (data > d.offset || e.compressed > d.offset - data) {
      scan.problem = "zip entry " + e.name + " runs past its end (truncated?)";
      return scan;
    }
    // LibTorch stores entries uncompressed; a compressed one is not ours to inflate here.
    if (e.method != 0) continue;
    uint32_t crc = 0;
    if (e.compressed != e.uncompressed || !f.crc32_of(data, e.compressed, crc) || crc != e.crc) {
      scan.crc_mismatches.push_back(e.name);
    }
  }
  return scan;
}

bool is_tensor_data_entry(const std::string& entry) {
  static const std::regex kData(R"([^/]+/data/[0-9]+)");
  return std::regex_match(entry, kData);
}

std::vector<std::string> require_sound_zip(const std::string& path, const std::string& what) {
  const ZipScan scan = scan_zip(path);
  if (!scan.problem.empty()) throw UserError(path + ": not " + what + ", or damaged (" + scan.problem + ")");
  std::vector<std::string> tensors;
  for (const std::string& entry : scan.crc_mismatches) {
    if (!is_tensor_data_entry(entry)) throw UserError(path + ": damaged: " + entry + " fails its CRC-32 check");
    tensors.push_back(entry);
  }
  return tensors;
}

}  // namespace seqmatchnet
