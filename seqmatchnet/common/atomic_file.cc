#include "seqmatchnet/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <streambuf>
#include <vector>

namespace seqmatchnet {

namespace {

namespace fs = std::filesystem;

// A stream buffer that writes to a file descriptor and never tells the stream that a write
// failed: it keeps the first errno, drops everything after it, and leaves the reporting to
// write_stream_atomically. Short writes and EINTR are retried.
class FileSink : public std::streambuf {
 public:
  explicit FileSink(int fd) : fd_(fd), buffer_(kBufferSize) { restart(); }

  // Writes out what is buffered; the first errno of a failed write so far, 0 when none failed.
  int finish() {
    drain();
    return error_;
  }

 protected:
  int_type overflow(int_type c) override {
    drain();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* data, std::streamsize n) override {
    if (static_cast<size_t>(n) < buffer_.size()) return std::streambuf::xsputn(data, n);
    drain();  // large blocks (tensor data) go to the file as they are, without a copy
    put(data, static_cast<size_t>(n));
    return n;
  }
  int sync() override {
    drain();
    return 0;
  }

 private:
  static constexpr size_t kBufferSize = size_t{1} << 16;

  void restart() { setp(buffer_.data(), buffer_.data() + buffer_.size()); }
  void drain() {
    put(pbase(), static_cast<size_t>(pptr() - pbase()));
    restart();
  }
  void put(const char* data, size_t n) {
    while (n > 0 && error_ == 0) {
      const ssize_t written = ::write(fd_, data, n);
      if (written < 0 && errno == EINTR) continue;
      if (written <= 0) {
        error_ = written < 0 ? errno : EIO;
        return;
      }
      data += written;
      n -= static_cast<size_t>(written);
    }
  }

  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

fs::path folder_of(const std::string& path) {
  const fs::path target(path);
  return target.has_parent_path() ? target.parent_path() : fs::path(".");
}

// The temporary beside `path`, after checking that the folder is there.
std::string temporary_for(const std::string& path) {
  static std::atomic<int> counter{0};
  const fs::path folder = folder_of(path);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw UserError(path + ": cannot write: folder '" + folder.string() + "' does not exist");
  }
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
}

// Flushes `fd` to the disk and closes it: the errno of the first of the two that failed, or 0.
int sync_and_close(int fd) {
  int error = ::fsync(fd) == 0 ? 0 : errno;
  if (::close(fd) != 0 && error == 0) error = errno;  // the descriptor is gone either way
  return error;
}

// Removes the temporary of a failed write and throws that write's error.
[[noreturn]] void abandon(const std::string& temporary, const std::string& path, int error) {
  ::unlink(temporary.c_str());
  throw write_error(path, error);
}

// Renames the complete temporary onto `path`, then syncs the folder so that the rename itself
// survives a power cut (best effort: not every file system can sync a folder, and the data is
// safe either way).
void publish(const std::string& temporary, const std::string& path) {
  if (::rename(temporary.c_str(), path.c_str()) != 0) abandon(temporary, path, errno);
  const int folder = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (folder >= 0) {
    ::fsync(folder);
    ::close(folder);
  }
}

}  // namespace

UserError write_error(const std::string& path, int error_number) {
  return UserError(path + ": cannot write: " + std::strerror(error_number));
}

void write_stream_atomically(const std::string& path, const std::function<void(std::ostream& out)>& write) {
  const std::string temporary = temporary_for(path);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw write_error(path, errno);
  int error = 0;
  {
    FileSink sink(fd);
    std::ostream out(&sink);
    try {
      write(out);
    } catch (...) {
      ::close(fd);
      ::unlink(temporary.c_str());
      throw;
    }
    error = sink.finish();
  }
  const int closed = sync_and_close(fd);
  if (error == 0) error = closed;
  if (error != 0) abandon(temporary, path, error);
  publish(temporary, path);
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string temporary = temporary_for(path);
  try {
    write(temporary);
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
  // The library has closed the file, but its data may still be only in memory: an fsync through
  // a new descriptor reports a write-back failure nobody has seen yet (Linux >= 4.16).
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  const int error = fd < 0 ? errno : sync_and_close(fd);
  if (error != 0) abandon(temporary, path, error);
  publish(temporary, path);
}

void write_text_file(const std::string& path, const std::string& text) {
  write_stream_atomically(path, [&](std::ostream& out) { out << text; });
}

void write_bytes_file(const std::string& path, const unsigned char* data, size_t size) {
  write_stream_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  });
}

}  // namespace seqmatchnet
