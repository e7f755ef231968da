#include "seqmatchnet/distributed/communicator.h"

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <glog/logging.h>
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

namespace seqmatchnet {

namespace {

using Clock = std::chrono::steady_clock;

struct Peer {
  std::string host;
  int64_t pid = 0;
};

std::string hostname() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "localhost";
  return name;
}

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && (line.back() == ' ' || line.back() == '.')) line.pop_back();
  return line;
}

std::string reason_of(const std::exception& e) {
  if (const auto* c10 = dynamic_cast<const c10::Error*>(&e)) return first_line(c10->what_without_backtrace());
  return first_line(e.what());
}

// A process on this machine that still runs (a zombie, dead but not yet reaped, does not).
bool process_runs(int64_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const size_t paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] != 'Z' && text[paren + 2] != 'X';
}

std::vector<uint8_t> bytes(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }
std::string text(const std::vector<uint8_t>& b) { return std::string(b.begin(), b.end()); }

bool is_loopback(const std::string& address) {
  return address == "localhost" || address.rfind("127.", 0) == 0 || address == "::1";
}

// glog's level, raised while the TCPStore client connects: c10d logs every failed connect as
// an ERROR line of its own, which the one-line rendezvous error below replaces.
class QuietGlog {
 public:
  QuietGlog() : saved_(FLAGS_minloglevel) { FLAGS_minloglevel = google::GLOG_FATAL; }
  ~QuietGlog() { FLAGS_minloglevel = saved_; }

 private:
  int saved_;
};

}  // namespace

struct Communicator::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;
  std::string host;
  std::vector<Peer> peers;  // by rank
  std::string rendezvous;   // where, for messages
};

Communicator::Communicator(const World& world, const CommunicatorOptions& options)
    : world_(world), options_(options) {
  if (!world_.distributed()) return;
  // A write to a lost peer's socket must fail with EPIPE, which Gloo raises and all_reduce turns
  // into "lost rank N", not kill this worker with SIGPIPE (seen once in a whole-suite run: the
  // survivor of CommunicatorTest.AKilledPeerIsNamedByTheSurvivorWithinSeconds died of signal 13).
  // Process-wide and kept, on purpose: a worker writes only to its log, its run folder and its
  // sockets, and a write to a closed pipe then fails with an error instead of ending the worker.
  signal(SIGPIPE, SIG_IGN);
  group_ = std::make_unique<Group>();
  Group& g = *group_;
  g.host = hostname();
  const auto rendezvous_ms = std::chrono::duration_cast<std::chrono::milliseconds>(options_.rendezvous_timeout);
  g.rendezvous = world_.store_file.empty() ? fmt::format("{}:{}", world_.master_addr, world_.master_port)
                                           : "file " + world_.store_file;
  try {
    const QuietGlog quiet;
    if (world_.store_file.empty()) {
      c10d::TCPStoreOptions o;
      o.port = static_cast<std::uint16_t>(world_.master_port);
      o.isServer = world_.rank == 0 && !world_.agent_store;
      o.numWorkers = static_cast<size_t>(world_.size);
      o.waitWorkers = true;
      o.timeout = rendezvous_ms;
      g.store = c10::make_intrusive<c10d::TCPStore>(world_.master_addr, o);
      if (world_.agent_store) {
        g.store = c10::make_intrusive<c10d::PrefixStore>(fmt::format("/worker/attempt_{}", world_.restart_count), g.store);
      }
    } else {
      g.store = c10::make_intrusive<c10d::FileStore>(world_.store_file, static_cast<int>(world_.size));
      g.store->setTimeout(rendezvous_ms);
    }
    auto gloo_options = c10d::ProcessGroupGloo::Options::create(
        std::chrono::duration_cast<std::chrono::milliseconds>(options_.collective_timeout));
    // One machine: Gloo's pairs listen on loopback only. Several: the interface GLOO_SOCKET_IFNAME
    // names (as torch.distributed), else the address this host's name resolves to.
    const char* interface = std::getenv("GLOO_SOCKET_IFNAME");
    if (interface != nullptr && *interface != '\0') {
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(interface));
    } else if (!world_.store_file.empty() || is_loopback(world_.master_addr)) {
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    } else {
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    }
    gloo_options->threads = static_cast<int>(options_.gloo_threads);
    g.gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(g.store, static_cast<int>(world_.rank),
                                                         static_cast<int>(world_.size), gloo_options);
    // Who is who, so that a failed collective can name the rank that went away.
    g.store->set(fmt::format("seqmatchnet/peer/{}", world_.rank), bytes(fmt::format("{} {}", g.host, getpid())));
    g.peers.resize(static_cast<size_t>(world_.size));
    for (int64_t r = 0; r < world_.size; ++r) {
      std::istringstream peer(text(g.store->get(fmt::format("seqmatchnet/peer/{}", r))));
      peer >> g.peers[static_cast<size_t>(r)].host >> g.peers[static_cast<size_t>(r)].pid;
    }
  } catch (const std::exception& e) {
    throw DistributedError(fmt::format("rank {}: rendezvous at {} not complete after {} s ({}): are all {} workers "
                                       "started, and MASTER_ADDR / MASTER_PORT those of rank 0?",
                                       world_.rank, g.rendezvous, options_.rendezvous_timeout.count(), reason_of(e),
                                       world_.size));
  }
}

Communicator::~Communicator() = default;

void Communicator::lost(const std::string& operation, const std::string& reason) const {
  // A killed peer's sockets close before its process is reaped: give /proc a moment to say so.
  std::vector<std::string> gone;
  for (int attempt = 0; attempt < 20 && gone.empty(); ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (size_t r = 0; r < group_->peers.size(); ++r) {
      const Peer& p = group_->peers[r];
      if (static_cast<int64_t>(r) != world_.rank && p.host == group_->host && !process_runs(p.pid)) {
        gone.push_back(fmt::format("rank {} (pid {} on {}, no longer running)", r, p.pid, p.host));
      }
    }
  }
  std::string who = gone.empty() ? "a peer" : gone.front();
  for (size_t i = 1; i < gone.size(); ++i) who += ", " + gone[i];
  throw DistributedError(fmt::format("rank {}: lost {} during {}: {}", world_.rank, who, operation, reason));
}

void Communicator::all_reduce_sum(torch::Tensor& t) {
  if (!group_) return;
  std::vector<at::Tensor> tensors{t};
  try {
    group_->gloo->allreduce(tensors)->wait();
  } catch (const std::exception& e) {
    lost("all_reduce", reason_of(e));
  }
}

torch::Tensor Communicator::all_gather_rows(const torch::Tensor& local) {
  if (!group_) return local;
  const torch::Tensor input = local.contiguous();
  std::vector<at::Tensor> count{torch::tensor({input.size(0)}, torch::kInt64)};
  std::vector<std::vector<at::Tensor>> counts(1);
  for (int64_t r = 0; r < world_.size; ++r) counts[0].push_back(torch::empty({1}, torch::kInt64));
  try {
    group_->gloo->allgather(counts, count)->wait();
    int64_t most = 0;
    for (const auto& c : counts[0]) most = std::max(most, c.item<int64_t>());
    std::vector<int64_t> shape = input.sizes().vec();
    shape[0] = most;
    std::vector<at::Tensor> padded{torch::zeros(shape, input.options())};
    padded[0].narrow(0, 0, input.size(0)).copy_(input);
    std::vector<std::vector<at::Tensor>> gathered(1);
    for (int64_t r = 0; r < world_.size; ++r) gathered[0].push_back(torch::empty(shape, input.options()));
    group_->gloo->allgather(gathered, padded)->wait();
    std::vector<torch::Tensor> parts;
    for (int64_t r = 0; r < world_.size; ++r) {
      parts.push_back(gathered[0][static_cast<size_t>(r)].narrow(0, 0, counts[0][static_cast<size_t>(r)].item<int64_t>()));
    }
    return torch::cat(parts, 0);
  } catch (const DistributedError&) {
    throw;
  } catch (const std::exception& e) {
    lost("all_gather", reason_of(e));
  }
}

void Communicator::broadcast_from_rank0(torch::Tensor& t) {
  if (!group_) return;
  std::vector<at::Tensor> tensors{t};
  try {
    c10d::BroadcastOptions o;
    o.rootRank = 0;
    group_->gloo->broadcast(tensors, o)->wait();
  } catch (const std::exception& e) {
    lost("broadcast", reason_of(e));
  }
}

void Communicator::publish(const std::string& key, const std::string& value) {
  if (!group_) return;
  try {
    group_->store->set("seqmatchnet/" + key, bytes(value));
  } catch (const std::exception& e) {
    lost("publish " + key, reason_of(e));
  }
}

std::string Communicator::wait_for_rank0(const std::string& key) {
  if (!group_) return "";
  return wait_for_key("seqmatchnet/" + key, 0, "the wait for rank 0's " + key);
}

std::string Communicator::wait_for_key(const std::string& full, int64_t from, const std::string& what) {
  const Peer& peer = group_->peers[static_cast<size_t>(from)];
  for (;;) {
    const auto start = Clock::now();
    try {
      group_->store->wait({full}, std::chrono::milliseconds(1000));
      return text(group_->store->get(full));
    } catch (const std::exception& e) {
      // A wait that ran its second is the peer still at work; one that failed sooner is a store
      // that went away with rank 0 (the TCPStore is served by rank 0's process).
      const bool store_gone = Clock::now() - start < std::chrono::milliseconds(900);
      if (store_gone || (peer.host == group_->host && !process_runs(peer.pid))) lost(what, reason_of(e));
    }
  }
}

void Communicator::wait_for_all(const std::string& what) {
  if (!group_) return;
  const std::string meeting = fmt::format("seqmatchnet/meeting/{}/", meetings_++);
  try {
    group_->store->set(meeting + std::to_string(world_.rank), bytes("here"));
  } catch (const std::exception& e) {
    lost(what, reason_of(e));
  }
  for (int64_t r = 0; r < world_.size; ++r) {
    if (r != world_.rank) wait_for_key(meeting + std::to_string(r), r, what);
  }
}

}  // namespace seqmatchnet
