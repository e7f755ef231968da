#pragma once
// Progress of long work: a bar with rate and ETA on a terminal, periodic log lines otherwise;
// nothing when the log is quieter than info.

#include <chrono>
#include <cstdint>
#include <string>

namespace seqmatchnet {

class Progress {
 public:
  // total: units of work (queries, cells, ...); unit: their name for the rate ("queries").
  Progress(std::string label, int64_t total, std::string unit);
  ~Progress();

  // Advances by `n` units; `note` (e.g. "loss 0.123") is shown after the bar.
  void advance(int64_t n, const std::string& note = "");
  // Ends the bar (prints the final state once).
  void finish(const std::string& note = "");

 private:
  void render(bool final_line, const std::string& note);

  std::string label_;
  std::string unit_;
  int64_t total_;
  int64_t done_ = 0;
  bool terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_render_;
};

}  // namespace seqmatchnet
