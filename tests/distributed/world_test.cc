// The job a process belongs to, from the environment torchrun and schedulers set.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <initializer_list>
#include <string>
#include <utility>

#include "seqmatchnet/distributed/world.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

const char* const kVariables[] = {"RANK", "WORLD_SIZE", "LOCAL_RANK", "LOCAL_WORLD_SIZE",
                                  "MASTER_ADDR", "MASTER_PORT", "SEQMATCHNET_STORE_FILE",
                                  "TORCHELASTIC_USE_AGENT_STORE", "TORCHELASTIC_RESTART_COUNT"};

// Sets exactly `values` among the variables world_from_environment reads.
void environment(std::initializer_list<std::pair<const char*, const char*>> values) {
  for (const char* v : kVariables) unsetenv(v);
  for (const auto& [name, value] : values) setenv(name, value, 1);
}

class WorldFromEnvironment : public ::testing::Test {
 protected:
  void TearDown() override { environment({}); }
};

TEST_F(WorldFromEnvironment, WithoutRankAndWorldSizeTheProcessIsAlone) {
  environment({{"MASTER_PORT", "1234"}});
  const World w = world_from_environment();
  EXPECT_EQ(w.rank, 0);
  EXPECT_EQ(w.size, 1);
  EXPECT_FALSE(w.distributed());
  EXPECT_TRUE(w.is_writer());
}

TEST_F(WorldFromEnvironment, ReadsTorchrunsVariables) {
  environment({{"RANK", "5"}, {"WORLD_SIZE", "8"}, {"LOCAL_RANK", "1"}, {"LOCAL_WORLD_SIZE", "4"},
               {"MASTER_ADDR", "node3"}, {"MASTER_PORT", "29400"}, {"TORCHELASTIC_USE_AGENT_STORE", "True"},
               {"TORCHELASTIC_RESTART_COUNT", "2"}});
  const World w = world_from_environment();
  EXPECT_EQ(w.rank, 5);
  EXPECT_EQ(w.size, 8);
  EXPECT_EQ(w.local_rank, 1);
  EXPECT_EQ(w.local_size, 4);
  EXPECT_EQ(w.master_addr, "node3");
  EXPECT_EQ(w.master_port, 29400);
  EXPECT_EQ(w.store_file, "");
  EXPECT_TRUE(w.agent_store);  // torchrun's agent serves the store: rank 0 starts none
  EXPECT_EQ(w.restart_count, 2);
  EXPECT_FALSE(w.is_writer());
}

TEST_F(WorldFromEnvironment, ABareRankPairIsOneMachineWithTheDefaultMaster) {
  environment({{"RANK", "1"}, {"WORLD_SIZE", "3"}, {"SEQMATCHNET_STORE_FILE", "/tmp/s"}});
  const World w = world_from_environment();
  EXPECT_EQ(w.local_rank, 1);
  EXPECT_EQ(w.local_size, 3);
  EXPECT_EQ(w.master_addr, "127.0.0.1");
  EXPECT_EQ(w.master_port, 29500);
  EXPECT_EQ(w.store_file, "/tmp/s");
  EXPECT_FALSE(w.agent_store);
}

TEST_F(WorldFromEnvironment, BadValuesAreOneLineNamingTheVariable) {
  environment({{"RANK", "2"}, {"WORLD_SIZE", "2"}});
  EXPECT_EQ(test::error_of([] { world_from_environment(); }),
            "environment variable RANK=2: expected an integer in [0, 1]");
  environment({{"RANK", "0"}, {"WORLD_SIZE", "two"}});
  EXPECT_TRUE(test::contains(test::error_of([] { world_from_environment(); }), "WORLD_SIZE=two"));
  environment({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", "70000"}});
  EXPECT_EQ(test::error_of([] { world_from_environment(); }),
            "environment variable MASTER_PORT=70000: expected an integer in [1, 65535]");
  environment({{"RANK", "0"}});
  EXPECT_EQ(test::error_of([] { world_from_environment(); }),
            "environment variable RANK is set without WORLD_SIZE (a distributed worker needs both)");
}

TEST(ThreadsPerWorker, SharesTheCoresAmongTheLocalWorkersUnlessSet) {
  World w;
  w.size = w.local_size = 1024;  // more workers than any core count: at least one thread each
  EXPECT_EQ(threads_per_worker(0, w), 1);
  EXPECT_EQ(threads_per_worker(3, w), 3);
  w.size = w.local_size = 1;
  EXPECT_GE(threads_per_worker(0, w), 1);
}

}  // namespace
}  // namespace seqmatchnet
