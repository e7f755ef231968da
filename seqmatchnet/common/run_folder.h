#pragma once
// A run's output folder: config.yaml (fully resolved), metrics.json, log.txt, checkpoints/,
// provenance.json (provenance/run_provenance.h).
//
// One process at a time works in a run folder (FolderLock, dir/.lock), and no command replaces
// another run's outputs by accident: what a command may do with a folder that already holds
// outputs is said by its RunFolderUse.

#include <string>

#include <nlohmann/json.hpp>

#include "seqmatchnet/common/folder_lock.h"

namespace seqmatchnet {

// What a command may do with a folder that already holds a run's outputs (config.yaml,
// metrics.json, log.txt, checkpoints/).
enum class RunFolderUse {
  kNewRun,     // train: refuse such a folder
  kResume,     // train --resume, reproduce's training runs: continue the run in it
  kOverwrite,  // train --overwrite: remove those outputs (and their temporaries), then start afresh
  kResults,    // eval, figures: replace earlier results of their own, but refuse a train run's
               // folder (one with checkpoints/), whose config.yaml and metrics.json they would replace
};

class RunFolder {
 public:
  // Throws the UserError the constructor would, for a folder in use by another process or
  // holding outputs that `use` must not replace, and otherwise changes nothing. For commands
  // to refuse before their long work (loading data, computing).
  static void check(const std::string& dir, RunFolderUse use);

  // Creates `dir` (and parents), locks it for this process (released when the process ends),
  // checks it as `check` does, under the lock, removes the previous outputs for kOverwrite, and
  // tees the log into dir/log.txt (appending, so a resumed run keeps its history). A refusal
  // leaves the folder as it was (at most an empty .lock is added, or dir created).
  RunFolder(std::string dir, RunFolderUse use);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  const std::string& dir() const { return dir_; }
  std::string file(const std::string& name) const;

  void write_config(const std::string& yaml) const;          // config.yaml, atomically
  void write_metrics(const nlohmann::json& metrics) const;   // metrics.json, atomically

  // Every later metrics.json carries `provenance` under "provenance" (where its numbers came from).
  void attach_provenance(nlohmann::json provenance) { provenance_ = std::move(provenance); }

 private:
  std::string dir_;
  FolderLock lock_;
  nlohmann::json provenance_;  // null until attached
};

// Console logging for the command line: "[time] [level] message" on stderr.
void configure_console_logging(bool verbose);

}  // namespace seqmatchnet
