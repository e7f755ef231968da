#pragma once
// A run's output folder: config.yaml (fully resolved), metrics.json, log.txt, checkpoints/,
// provenance.json (provenance/run_provenance.h).

#include <string>

#include <nlohmann/json.hpp>

namespace seqmatchnet {

class RunFolder {
 public:
  // Creates `dir` (and parents) and tees the log into dir/log.txt (appending, so a resumed run
  // keeps its history). UserError when the folder cannot be created.
  explicit RunFolder(std::string dir);
  ~RunFolder();

  const std::string& dir() const { return dir_; }
  std::string file(const std::string& name) const;

  void write_config(const std::string& yaml) const;          // config.yaml, atomically
  void write_metrics(const nlohmann::json& metrics) const;   // metrics.json, atomically

  // Every later metrics.json carries `provenance` under "provenance" (where its numbers came from).
  void attach_provenance(nlohmann::json provenance) { provenance_ = std::move(provenance); }

 private:
  std::string dir_;
  nlohmann::json provenance_;  // null until attached
};

// Console logging for the command line: "[time] [level] message" on stderr.
void configure_console_logging(bool verbose);

}  // namespace seqmatchnet
