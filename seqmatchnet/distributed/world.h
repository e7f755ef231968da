#pragma once
// Where this process stands in a data-parallel job: its rank among WORLD_SIZE workers, read from
// the environment that torchrun, SLURM scripts and `seqmatchnet train --nproc N` set:
//   RANK, WORLD_SIZE          this worker's global rank and the number of workers (both or neither);
//   LOCAL_RANK, LOCAL_WORLD_SIZE  its rank and the worker count on this machine (without
//                             them the job is taken to be on one machine);
//   MASTER_ADDR, MASTER_PORT  where rank 0 serves the c10d TCPStore (default 127.0.0.1:29500);
//   TORCHELASTIC_USE_AGENT_STORE=True   torchrun's agent already serves the TCPStore (its static
//                             rendezvous): every rank connects as a client, under the prefix
//                             /worker/attempt_<TORCHELASTIC_RESTART_COUNT> as torch.distributed;
//   SEQMATCHNET_STORE_FILE    instead of the TCPStore, a c10d FileStore at this path: what the
//                             local launcher uses, so that a one-machine job listens on no port
//                             for its rendezvous (LibTorch 1.13's TCPStore server binds every
//                             interface and has no option to bind 127.0.0.1).
// Without RANK and WORLD_SIZE a process is the only worker of its job.

#include <cstdint>
#include <string>

namespace seqmatchnet {

struct World {
  int64_t rank = 0;
  int64_t size = 1;
  int64_t local_rank = 0;
  int64_t local_size = 1;
  std::string master_addr = "127.0.0.1";
  int64_t master_port = 29500;
  std::string store_file;  // "" = TCPStore at master_addr:master_port
  bool agent_store = false;  // torchrun's agent serves the TCPStore; no rank starts one
  int64_t restart_count = 0; // torchrun's TORCHELASTIC_RESTART_COUNT: the store prefix's attempt

  bool distributed() const { return size > 1; }
  bool is_writer() const { return rank == 0; }  // the one worker that writes run folders and checkpoints
};

// Reads the variables above. UserError naming the variable for a value that is not a number in
// range (RANK outside [0, WORLD_SIZE), a port outside 1..65535, one of RANK / WORLD_SIZE alone).
World world_from_environment();

// The intra-op thread count for `threads` (0 = every hardware core): with several workers on
// one machine, 0 means the cores shared evenly among them (at least one each).
int64_t threads_per_worker(int64_t threads, const World& world);

}  // namespace seqmatchnet
