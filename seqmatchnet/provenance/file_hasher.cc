#include "seqmatchnet/provenance/file_hasher.h"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"

namespace seqmatchnet {

namespace {

// Digests known to this process, from cache files read or from files hashed. One map for the
// whole process: a suite's runs share it.
std::mutex& memory_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, FileHashCacheEntry>& memory() {
  static std::map<std::string, FileHashCacheEntry> m;
  return m;
}

constexpr int kCacheVersion = 1;

// The entries of a cache file; none when it is missing or unreadable (it is only a cache).
std::map<std::string, FileHashCacheEntry> read_cache_file(const std::string& file) {
  std::map<std::string, FileHashCacheEntry> entries;
  std::ifstream in(file);
  if (!in) return entries;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("version", 0) != kCacheVersion) return entries;
    for (const auto& [path, e] : j.at("files").items()) {
      entries[path] = FileHashCacheEntry{e.at("bytes").get<uint64_t>(), e.at("mtime_ns").get<int64_t>(),
                                 e.at("sha256").get<std::string>()};
    }
  } catch (const nlohmann::json::exception& e) {
    spdlog::debug("{}: unreadable hash cache ignored ({})", file, e.what());
    entries.clear();
  }
  return entries;
}

}  // namespace

std::string iso8601_utc(int64_t ns_since_epoch) {
  const std::time_t seconds = static_cast<std::time_t>(ns_since_epoch / 1000000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

FileHasher::FileHasher(std::string cache_file) : cache_file_(std::move(cache_file)) {
  if (cache_file_.empty()) return;
  entries_ = read_cache_file(cache_file_);
  std::lock_guard<std::mutex> lock(memory_mutex());
  for (const auto& [path, e] : entries_) memory().emplace(path, e);  // a digest of this process wins
}

HashedFile FileHasher::hash(const std::string& path) {
  HashedFile f;
  f.path = std::filesystem::absolute(path).lexically_normal().string();
  struct stat st {};
  if (::stat(f.path.c_str(), &st) != 0) throw UserError(path + ": input file not found (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw UserError(path + ": expected a file, found something else (a folder?)");
  f.bytes = static_cast<uint64_t>(st.st_size);
  f.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  f.modified = iso8601_utc(f.mtime_ns);
  ++stats_.files;
  {
    std::lock_guard<std::mutex> lock(memory_mutex());
    const auto it = memory().find(f.path);
    if (it != memory().end() && it->second.bytes == f.bytes && it->second.mtime_ns == f.mtime_ns) {
      f.sha256 = it->second.sha256;
      f.from_cache = true;
      remember(f);
      return f;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  f.sha256 = sha256_file(f.path);
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++stats_.hashed;
  stats_.bytes_hashed += f.bytes;
  {
    std::lock_guard<std::mutex> lock(memory_mutex());
    memory()[f.path] = FileHashCacheEntry{f.bytes, f.mtime_ns, f.sha256};
  }
  remember(f);
  return f;
}

void FileHasher::remember(const HashedFile& f) {
  FileHashCacheEntry& e = entries_[f.path];
  if (e.bytes == f.bytes && e.mtime_ns == f.mtime_ns && e.sha256 == f.sha256) return;
  e = FileHashCacheEntry{f.bytes, f.mtime_ns, f.sha256};
  dirty_ = true;
}

void FileHasher::save() const {
  if (cache_file_.empty() || !dirty_) return;
  nlohmann::json j;
  j["version"] = kCacheVersion;
  j["files"] = nlohmann::json::object();
  for (const auto& [path, e] : entries_) {
    j["files"][path] = {{"bytes", e.bytes}, {"mtime_ns", e.mtime_ns}, {"sha256", e.sha256}};
  }
  try {
    write_text_file(cache_file_, j.dump(1) + "\n");
  } catch (const std::exception& e) {
    spdlog::warn("{}: could not write the hash cache ({}); the next run hashes its inputs again", cache_file_, e.what());
  }
}

void FileHasher::log_summary() const {
  if (stats_.files == 0) return;
  const int64_t cached = stats_.files - stats_.hashed;
  if (stats_.hashed == 0) {
    spdlog::info("input files: {} SHA-256 digests from the cache (size and mtime unchanged)", cached);
    return;
  }
  const double mb = static_cast<double>(stats_.bytes_hashed) / 1e6;
  spdlog::info("input files: hashed {} ({:.1f} MB) in {:.2f} s ({:.0f} MB/s){}", stats_.hashed, mb, stats_.seconds,
               stats_.seconds > 0 ? mb / stats_.seconds : 0.0,
               cached > 0 ? fmt::format(", {} from the cache", cached) : std::string());
}

}  // namespace seqmatchnet
