#pragma once
// SHA-256 of a run's input files, cached by (path, size, modification time) so that a second
// run on the same multi-GB descriptor files costs a stat() per file instead of a full read.
//
// The cache is a JSON file (a run folder's .hash-cache.json) plus a process-wide memory of
// every file hashed so far: a suite that trains many models on one dataset reads it once.
// A cached digest is trusted only while size and modification time (ns) are unchanged; a
// missing or unreadable cache file is simply rebuilt.

#include <cstdint>
#include <map>
#include <string>

namespace seqmatchnet {

// A digest as the cache keeps it.
struct FileHashCacheEntry {
  uint64_t bytes = 0;
  int64_t mtime_ns = 0;
  std::string sha256;
};

struct HashedFile {
  std::string path;       // absolute, lexically normal
  uint64_t bytes = 0;
  int64_t mtime_ns = 0;   // modification time, ns since the epoch
  std::string modified;   // the same as ISO 8601 UTC, "2024-05-01T12:00:00Z"
  std::string sha256;     // 64 hex digits
  bool from_cache = false;
};

// What a FileHasher did, for the log and the provenance record.
struct HashingStats {
  int64_t files = 0;          // hash() calls
  int64_t hashed = 0;         // files read in full
  uint64_t bytes_hashed = 0;  // bytes read in full
  double seconds = 0;         // spent reading and hashing them
};

class FileHasher {
 public:
  // cache_file: where the cache persists ("" = the process memory only). Read now if present.
  explicit FileHasher(std::string cache_file);

  // The file's digest, from the cache when its size and mtime match. UserError naming the file
  // when it does not exist or cannot be read.
  HashedFile hash(const std::string& path);

  // Writes the cache file (atomically) when any digest was computed; a failure to write it
  // only costs the next run a re-read, so it is logged, not thrown.
  void save() const;

  // One log line: how many files, how many bytes were read, in how long (MB/s), how many came
  // from the cache. Nothing when no file was hashed.
  void log_summary() const;

  const HashingStats& stats() const { return stats_; }

 private:
  void remember(const HashedFile& f);  // into entries_, marking the cache file out of date

  std::string cache_file_;
  std::map<std::string, FileHashCacheEntry> entries_;  // what the cache file holds, and will hold
  HashingStats stats_;
  bool dirty_ = false;
};

// "2024-05-01T12:00:00Z" for a time in ns since the epoch (UTC).
std::string iso8601_utc(int64_t ns_since_epoch);

}  // namespace seqmatchnet
