#include "seqmatchnet/distributed/world.h"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <thread>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

std::optional<std::string> variable(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  return std::string(value);
}

// The integer value of `name` in [low, high], or `fallback` when it is unset.
int64_t integer_variable(const char* name, int64_t fallback, int64_t low, int64_t high) {
  const std::optional<std::string> text = variable(name);
  if (!text) return fallback;
  char* end = nullptr;
  const long long value = std::strtoll(text->c_str(), &end, 10);
  if (end == text->c_str() || *end != '\0' || value < low || value > high) {
    throw UserError("environment variable " + std::string(name) + "=" + *text + ": expected an integer in [" +
                    std::to_string(low) + ", " + std::to_string(high) + "]");
  }
  return value;
}

}  // namespace

World world_from_environment() {
  World w;
  const bool has_rank = variable("RANK").has_value(), has_size = variable("WORLD_SIZE").has_value();
  if (has_rank != has_size) {
    throw UserError(std::string("environment variable ") + (has_rank ? "RANK" : "WORLD_SIZE") + " is set without " +
                    (has_rank ? "WORLD_SIZE" : "RANK") + " (a distributed worker needs both)");
  }
  if (!has_rank) return w;
  w.size = integer_variable("WORLD_SIZE", 1, 1, 1 << 20);
  w.rank = integer_variable("RANK", 0, 0, w.size - 1);
  // torchrun sets both LOCAL_* variables; without LOCAL_WORLD_SIZE the job is taken to be on
  // one machine (the thread default then shares the cores among all its workers).
  w.local_size = integer_variable("LOCAL_WORLD_SIZE", w.size, 1, w.size);
  w.local_rank = integer_variable("LOCAL_RANK", w.rank % w.local_size, 0, w.local_size - 1);
  w.master_addr = variable("MASTER_ADDR").value_or(w.master_addr);
  w.master_port = integer_variable("MASTER_PORT", w.master_port, 1, 65535);
  w.store_file = variable("SEQMATCHNET_STORE_FILE").value_or("");
  w.agent_store = variable("TORCHELASTIC_USE_AGENT_STORE").value_or("") == "True";
  w.restart_count = integer_variable("TORCHELASTIC_RESTART_COUNT", 0, 0, 1 << 30);
  return w;
}

int64_t threads_per_worker(int64_t threads, const World& world) {
  if (threads > 0) return threads;
  const int64_t cores = std::max<int64_t>(1, std::thread::hardware_concurrency());
  return std::max<int64_t>(1, cores / world.local_size);
}

}  // namespace seqmatchnet
