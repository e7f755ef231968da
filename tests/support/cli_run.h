#pragma once
// Running the real seqmatchnet binary from a test, and checking what a user sees: what the CLI
// tests (tests/cli/, figures) share. The binary is SEQMATCHNET_BINARY, which the tests'
// CMakeLists defines.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <thread>
#include <vector>
#include <sstream>
#include <string>
#include <system_error>

#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace test {

struct RunResult {
  int exit_code = -1;  // -1 when the process did not exit normally (a signal, or no shell)
  std::string output;  // stdout and stderr together, in the order written
};

// Runs `SEQMATCHNET_BINARY ARGS` (ARGS as a shell splits them) with `dir` as its working folder
// and standard input from /dev/null. The output goes through a file beside `dir` (not in it, so
// that listings of the folder stay clean), removed again.
inline RunResult run_seqmatchnet_in(const std::filesystem::path& dir, const std::string& args) {
  const std::string output_file = dir.string() + ".output.txt";
  const std::string command = "cd '" + dir.string() + "' && '" + std::string(SEQMATCHNET_BINARY) + "' " + args +
                              " > '" + output_file + "' 2>&1 < /dev/null";
  const int status = std::system(command.c_str());
  RunResult result;
  if (status != -1 && WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  result.output = read_file(output_file);
  std::error_code ec;
  std::filesystem::remove(output_file, ec);
  return result;
}

// Starts `SEQMATCHNET_BINARY ARGS` in `dir` without waiting for it, stdout and stderr into
// `log_file`: a run a test signals while it works. Returns the child's process id.
inline pid_t start_seqmatchnet_in(const std::filesystem::path& dir, const std::string& log_file,
                                  const std::vector<std::string>& args) {
  std::vector<std::string> argv_strings = {SEQMATCHNET_BINARY};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    if (chdir(dir.c_str()) != 0) _exit(127);
    const int fd = ::open(log_file.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execv(SEQMATCHNET_BINARY, argv.data());
    _exit(127);
  }
  return child;
}

// Sends `signal` to `child` and waits up to `seconds` for it to exit; its wait status, or nullopt
// when it did not exit in time (it is then killed, so that no test leaves a process behind).
inline std::optional<int> stop_and_wait(pid_t child, int signal, int seconds) {
  if (kill(child, signal) != 0) return std::nullopt;
  int status = 0;
  for (int i = 0; i < seconds * 10; ++i) {
    if (waitpid(child, &status, WNOHANG) == child) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  return std::nullopt;
}

// What a user error looks like from outside: exit code 2, exactly one "seqmatchnet: error:" line,
// which is the last line and holds every needle, and no sign of a crash (no terminate, abort,
// stack frame, or "internal error").
inline void expect_user_error(const RunResult& r, std::initializer_list<std::string> needles) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  for (const char* crash : {"terminate called", "Exception raised from", "Aborted", "core dumped", "internal error",
                            "Segmentation fault", "what():", "frame #"}) {
    EXPECT_EQ(r.output.find(crash), std::string::npos) << "'" << crash << "' in:\n" << r.output;
  }
  const std::string prefix = "seqmatchnet: error: ";
  size_t count = 0;
  for (size_t at = r.output.find(prefix); at != std::string::npos; at = r.output.find(prefix, at + 1)) ++count;
  EXPECT_EQ(count, 1u) << r.output;
  std::string last;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) last = line;
  }
  ASSERT_FALSE(last.empty()) << "no output at all";
  EXPECT_EQ(last.rfind(prefix, 0), 0u) << "the error must be the last line, by itself:\n" << r.output;
  for (const std::string& needle : needles) {
    EXPECT_NE(last.find(needle), std::string::npos) << "'" << needle << "' missing from the error line:\n" << last;
  }
}

}  // namespace test
}  // namespace seqmatchnet
