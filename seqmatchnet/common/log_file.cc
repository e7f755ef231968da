#include "seqmatchnet/common/log_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>

#include <spdlog/sinks/base_sink.h>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

class LogFileSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  LogFileSink(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  ~LogFileSink() override { ::close(fd_); }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (failed_) return;
    spdlog::memory_buf_t line;
    formatter_->format(msg, line);
    const char* data = line.data();
    size_t left = line.size();
    while (left > 0) {
      const ssize_t written = ::write(fd_, data, left);
      if (written < 0 && errno == EINTR) continue;
      if (written <= 0) {
        // Not through spdlog: this runs inside the logger, under this sink's lock.
        std::fprintf(stderr, "seqmatchnet: warning: %s: cannot write: %s; the log continues on the console only\n",
                     path_.c_str(), written < 0 ? std::strerror(errno) : "nothing written");
        failed_ = true;
        return;
      }
      data += written;
      left -= static_cast<size_t>(written);
    }
  }
  void flush_() override {}  // nothing is buffered

 private:
  std::string path_;
  int fd_;
  bool failed_ = false;
};

}  // namespace

std::shared_ptr<spdlog::sinks::sink> open_log_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int error = errno;
    throw UserError(path + ": cannot open the log for writing (" + std::strerror(error) + ")");
  }
  return std::make_shared<LogFileSink>(path, fd);
}

}  // namespace seqmatchnet
