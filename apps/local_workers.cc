#include "apps/local_workers.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/provenance/host_info.h"

namespace seqmatchnet::cli {

namespace {

volatile sig_atomic_t g_forward_signal = 0;

void remember_signal(int signal) { g_forward_signal = signal; }

std::string this_program() {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw UserError("--nproc: cannot find this program's path (/proc/self/exe)");
  self[n] = '\0';
  return self;
}

pid_t start_worker(const std::string& program, const LocalLaunch& launch, int rank, const std::string& store_file) {
  std::vector<std::string> args{program};
  args.insert(args.end(), launch.arguments.begin(), launch.arguments.end());
  const pid_t pid = fork();
  if (pid < 0) throw UserError(std::string("--nproc: cannot start a worker (fork: ") + std::strerror(errno) + ")");
  if (pid > 0) return pid;
  setenv("RANK", std::to_string(rank).c_str(), 1);
  setenv("WORLD_SIZE", std::to_string(launch.workers).c_str(), 1);
  setenv("LOCAL_RANK", std::to_string(rank).c_str(), 1);
  setenv("LOCAL_WORLD_SIZE", std::to_string(launch.workers).c_str(), 1);
  setenv("MASTER_ADDR", "127.0.0.1", 1);
  setenv("MASTER_PORT", "29500", 0);
  setenv("SEQMATCHNET_STORE_FILE", store_file.c_str(), 1);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(program.c_str(), argv.data());
  std::fprintf(stderr, "seqmatchnet: error: worker rank %d: cannot run %s (%s)\n", rank, program.c_str(), std::strerror(errno));
  _exit(127);
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

std::string describe(int status) {
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "exited with status " + std::to_string(exit_code(status));
}

}  // namespace

std::vector<std::string> arguments_without_nproc(const std::vector<std::string>& command_line) {
  std::vector<std::string> out;
  for (size_t i = 1; i < command_line.size(); ++i) {
    const std::string& a = command_line[i];
    if (a == "--nproc") {
      ++i;
      continue;
    }
    if (a.rfind("--nproc=", 0) == 0) continue;
    out.push_back(a);
  }
  return out;
}

int run_local_workers(const LocalLaunch& launch) {
  const std::string program = this_program();
  std::string folder = (std::filesystem::temp_directory_path() / "seqmatchnet-rendezvous-XXXXXX").string();
  if (mkdtemp(folder.data()) == nullptr) {
    throw UserError("--nproc: cannot create a rendezvous folder in " + std::filesystem::temp_directory_path().string());
  }
  const std::string store_file = folder + "/store";
  struct sigaction forward {};
  forward.sa_handler = remember_signal;
  sigemptyset(&forward.sa_mask);
  sigaction(SIGTERM, &forward, nullptr);
  sigaction(SIGINT, &forward, nullptr);

  std::vector<pid_t> pids;
  for (int r = 0; r < launch.workers; ++r) pids.push_back(start_worker(program, launch, r, store_file));
  std::vector<bool> running(pids.size(), true);
  int remaining = launch.workers, result = 0, stopped = 0;
  bool failed = false, terminated = false, killed = false;
  std::chrono::steady_clock::time_point failed_at;
  while (remaining > 0) {
    if (g_forward_signal != 0) {
      for (size_t r = 0; r < pids.size(); ++r) {
        if (running[r]) kill(pids[r], g_forward_signal);
      }
      g_forward_signal = 0;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (size_t r = 0; r < pids.size(); ++r) {
        if (pids[r] != pid || !running[r]) continue;
        running[r] = false;
        --remaining;
        const int code = exit_code(status);
        if (code == kInterruptedExitCode) ++stopped;
        if (code != 0 && code != kInterruptedExitCode && !failed) {
          std::fprintf(stderr, "seqmatchnet: error: worker rank %zu (pid %d) %s\n", r, static_cast<int>(pid),
                       describe(status).c_str());
          failed = true;
          failed_at = std::chrono::steady_clock::now();
          result = code;
        }
      }
      continue;
    }
    if (failed) {
      const auto waited = std::chrono::steady_clock::now() - failed_at;
      if (!terminated && waited >= launch.grace) {
        for (size_t r = 0; r < pids.size(); ++r) {
          if (running[r]) kill(pids[r], SIGTERM);
        }
        terminated = true;
      }
      if (!killed && waited >= launch.deadline) {
        killed = true;
        for (size_t r = 0; r < pids.size(); ++r) {
          if (!running[r]) continue;
          std::fprintf(stderr, "seqmatchnet: error: worker rank %zu (pid %d) still running %lld s after the failure; killed\n",
                       r, static_cast<int>(pids[r]), static_cast<long long>(launch.deadline.count()));
          kill(pids[r], SIGKILL);
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::error_code ec;
  std::filesystem::remove_all(folder, ec);
  if (failed) return result;
  return stopped > 0 ? kInterruptedExitCode : 0;
}

std::optional<int> run_local_workers_for_nproc(int nproc, bool in_job) {
  if (nproc <= 1) return std::nullopt;
  if (in_job) {
    throw UserError("--nproc: RANK and WORLD_SIZE are set, so this process already is a worker of a job "
                    "(torchrun or a scheduler started it): leave --nproc out");
  }
  LocalLaunch launch;
  launch.workers = nproc;
  launch.arguments = arguments_without_nproc(command_line());
  return run_local_workers(launch);
}

}  // namespace seqmatchnet::cli
