#pragma once
// `seqmatchnet train ... --nproc N`: this process becomes a launcher that starts N workers of
// the same program on this machine (fork + exec of this binary with the same arguments, less
// --nproc), with the environment torchrun would give them (RANK, WORLD_SIZE, LOCAL_RANK,
// LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT) and SEQMATCHNET_STORE_FILE, a c10d FileStore in
// a fresh temporary folder, so that the rendezvous listens on no port (distributed/world.h).
//
// It forwards SIGTERM / SIGINT to every worker, and when a worker fails (non-zero exit or a
// signal) prints one line naming its rank, sends the others SIGTERM after `grace` (they
// normally notice the loss themselves within a second and exit with their own line) and
// SIGKILL after `deadline`. It never waits without a bound for a worker that has lost a peer.

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace seqmatchnet::cli {

struct LocalLaunch {
  int workers = 2;
  std::vector<std::string> arguments;  // argv of each worker after the program, --nproc removed
  std::chrono::seconds grace{5};
  std::chrono::seconds deadline{60};
};

// Runs the workers to their end. Returns 0 when every worker succeeded, 143 when they stopped
// on a stop request, and otherwise the exit code of the first that failed (128 + the
// signal for one killed by a signal).
int run_local_workers(const LocalLaunch& launch);

// A command line (program first) without the program and the option `--nproc N` / `--nproc=N`.
std::vector<std::string> arguments_without_nproc(const std::vector<std::string>& command_line);

// A command's `--nproc N` (train, eval): with N > 1, runs N local workers of this process's
// command line (less --nproc) and returns run_local_workers' exit code; with N <= 1, nothing
// (the caller goes on, as a worker of a job when RANK and WORLD_SIZE are set). UserError when
// N > 1 and `in_job` (torchrun or a scheduler already started this process as a worker).
std::optional<int> run_local_workers_for_nproc(int nproc, bool in_job);

}  // namespace seqmatchnet::cli
