#pragma once
// The options of a command that runs as a distributed job (train, eval): how many local workers
// to start, and how long a worker waits for the others. The help texts say what a worker of
// that command does and what it waits for.

#include <chrono>
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "seqmatchnet/distributed/communicator.h"

namespace seqmatchnet::cli {

struct JobArgs {
  int nproc = 1;                     // local workers to launch (1 = this process does the work)
  int64_t rendezvous_timeout = 300;  // seconds
  int64_t collective_timeout = 60;   // seconds

  CommunicatorOptions communicator() const {
    CommunicatorOptions o;
    o.rendezvous_timeout = std::chrono::seconds(rendezvous_timeout);
    o.collective_timeout = std::chrono::seconds(collective_timeout);
    return o;
  }
};

// --nproc, --rendezvous-timeout, --collective-timeout on `cmd`.
inline void add_job_options(CLI::App* cmd, JobArgs& job, const std::string& nproc_help,
                            const std::string& collective_help) {
  cmd->add_option("--nproc", job.nproc, nproc_help)->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_option("--rendezvous-timeout", job.rendezvous_timeout,
                  "Seconds a worker waits for all the others to join (torchrun / SLURM jobs too)")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
  cmd->add_option("--collective-timeout", job.collective_timeout, collective_help)
      ->check(CLI::Range(1, 86400))
      ->capture_default_str();
}

}  // namespace seqmatchnet::cli
