// c10d through the Communicator with two real processes (forked) meeting at a FileStore:
// all-reduce, all-gather of unequal shares, broadcast, rank 0's verdicts; a lost peer and a
// rendezvous nobody comes to are one line each, within their bounds.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include <torch/torch.h>

#include "seqmatchnet/distributed/communicator.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

using std::chrono::seconds;

class CommunicatorTest : public test::TempFolderTest {
 protected:
  CommunicatorTest() : TempFolderTest("seqmatchnet_communicator_") {}

  World world(int64_t rank, int64_t size) const {
    World w;
    w.rank = rank;
    w.size = w.local_size = size;
    w.local_rank = rank;
    w.store_file = path("store");
    return w;
  }

  // Runs `body(rank)` in `size` forked processes; each writes what it has to say into
  // <dir>/rank<r>.txt. Returns the exit codes (kill -9 after 60 s: -1).
  std::vector<int> run_ranks(int64_t size, const std::function<int(int64_t)>& body) const {
    std::vector<pid_t> pids;
    for (int64_t r = 0; r < size; ++r) {
      const pid_t pid = fork();
      if (pid == 0) {
        torch::set_num_threads(1);
        int code = 1;
        try {
          code = body(r);
        } catch (const std::exception& e) {
          std::ofstream(path("rank" + std::to_string(r) + ".txt"), std::ios::app) << "exception: " << e.what() << "\n";
          code = 3;
        }
        _exit(code);
      }
      pids.push_back(pid);
    }
    std::vector<int> codes;
    const auto deadline = std::chrono::steady_clock::now() + seconds(60);
    for (pid_t pid : pids) {
      int status = 0;
      while (waitpid(pid, &status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() > deadline) {
          kill(pid, SIGKILL);
          waitpid(pid, &status, 0);
          status = -1;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      codes.push_back(status == -1 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status));
    }
    return codes;
  }

  std::string said(int64_t rank) const { return test::read_file(path("rank" + std::to_string(rank) + ".txt")); }
};

TEST_F(CommunicatorTest, TwoProcessesSumGatherAndBroadcast) {
  const auto codes = run_ranks(2, [&](int64_t rank) {
    CommunicatorOptions options;
    options.rendezvous_timeout = seconds(30);
    Communicator comm(world(rank, 2), options);
    torch::Tensor t = torch::full({3}, static_cast<float>(rank + 1));
    comm.all_reduce_sum(t);
    // Rank 0 gives two rows, rank 1 one: gathered in rank order.
    const torch::Tensor local = rank == 0 ? torch::tensor({{1, 2}, {3, 4}}, torch::kInt64) : torch::tensor({{5, 6}}, torch::kInt64);
    const torch::Tensor all = comm.all_gather_rows(local);
    torch::Tensor b = torch::full({2}, static_cast<double>(10 * (rank + 1)), torch::kFloat64);
    comm.broadcast_from_rank0(b);
    std::string verdict;
    if (rank == 0) {
      comm.publish("verdict", "go on");
    } else {
      verdict = comm.wait_for_rank0("verdict");
    }
    const bool ok = torch::equal(t, torch::full({3}, 3.0f)) &&
                    torch::equal(all, torch::tensor({{1, 2}, {3, 4}, {5, 6}}, torch::kInt64)) &&
                    torch::equal(b, torch::full({2}, 10.0, torch::kFloat64)) && (rank == 0 || verdict == "go on");
    return ok ? 0 : 4;
  });
  EXPECT_EQ(codes, (std::vector<int>{0, 0})) << said(0) << said(1);
}

TEST_F(CommunicatorTest, AKilledPeerIsNamedByTheSurvivorWithinSeconds) {
  const auto start = std::chrono::steady_clock::now();
  const auto codes = run_ranks(2, [&](int64_t rank) {
    CommunicatorOptions options;
    options.rendezvous_timeout = seconds(30);
    options.collective_timeout = seconds(50);  // the loss must be seen long before this
    Communicator comm(world(rank, 2), options);
    torch::Tensor t = torch::ones({4});
    comm.all_reduce_sum(t);
    if (rank == 1) kill(getpid(), SIGKILL);
    try {
      comm.all_reduce_sum(t);
    } catch (const DistributedError& e) {
      std::ofstream(path("rank0.txt")) << e.what();
      return 5;
    }
    return 0;
  });
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(codes, (std::vector<int>{5, 100 + SIGKILL}));
  const std::string message = said(0);
  EXPECT_TRUE(test::contains(message, "rank 0: lost rank 1 (pid ")) << message;
  EXPECT_TRUE(test::contains(message, "no longer running) during all_reduce")) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_LT(elapsed, 40.0);
}

TEST_F(CommunicatorTest, ARendezvousNobodyComesToIsOneLineAfterItsTimeout) {
  CommunicatorOptions options;
  options.rendezvous_timeout = seconds(2);
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  try {
    Communicator comm(world(1, 2), options);
  } catch (const DistributedError& e) {
    message = e.what();
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(test::contains(message, "rank 1: rendezvous at file " + path("store") + " not complete after 2 s"))
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_GE(elapsed, 1.5);
  EXPECT_LT(elapsed, 30.0);
}

TEST_F(CommunicatorTest, AMasterThatCannotBeReachedIsOneLineAfterItsTimeout) {
  World w = world(1, 2);
  w.store_file.clear();  // TCPStore client only: it connects and listens on nothing
  w.master_addr = "127.0.0.1";
  w.master_port = 9;     // discard: nothing listens there
  CommunicatorOptions options;
  options.rendezvous_timeout = seconds(2);
  std::string message;
  try {
    Communicator comm(w, options);
  } catch (const DistributedError& e) {
    message = e.what();
  }
  EXPECT_TRUE(test::contains(message, "rank 1: rendezvous at 127.0.0.1:9 not complete after 2 s")) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(CommunicatorAlone, AWorldOfOneNeedsNoRendezvousAndCollectivesAreTheIdentity) {
  Communicator comm(World{}, CommunicatorOptions{});
  torch::Tensor t = torch::arange(4, torch::kFloat32);
  comm.all_reduce_sum(t);
  EXPECT_TRUE(torch::equal(t, torch::arange(4, torch::kFloat32)));
  EXPECT_TRUE(torch::equal(comm.all_gather_rows(t), t));
}

}  // namespace
}  // namespace seqmatchnet
