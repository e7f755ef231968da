#include "seqmatchnet/common/run_folder.h"

#include <filesystem>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/log_file.h"

namespace seqmatchnet {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPattern = "[%Y-%m-%d %H:%M:%S] [%l] %v";

// What a run writes into its folder: what a new run there would replace.
const char* const kRunOutputs[] = {"checkpoints", "metrics.json", "config.yaml", "log.txt"};

// The run outputs present in `dir`, as "checkpoints/, metrics.json" ("" when none).
std::string run_outputs_in(const fs::path& dir) {
  std::string present;
  for (const char* name : kRunOutputs) {
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(dir / name, ec);
    if (!fs::exists(status)) continue;
    if (!present.empty()) present += ", ";
    present += std::string(name) + (fs::is_directory(status) ? "/" : "");
  }
  return present;
}

// The refusal of `use` for what `dir` holds; returns when there is none.
void refuse_contents(const std::string& dir, RunFolderUse use) {
  if (use == RunFolderUse::kNewRun) {
    const std::string present = run_outputs_in(dir);
    if (present.empty()) return;
    throw UserError(dir + ": holds a run already (" + present + "); continue it with --resume " + dir +
                    ", replace it with --overwrite, or choose another --out");
  }
  if (use == RunFolderUse::kResults && fs::is_directory(fs::path(dir) / "checkpoints")) {
    throw UserError(dir + ": holds a train run (checkpoints/), whose config.yaml and metrics.json this would "
                          "replace; choose another --out");
  }
}

// --overwrite: the previous run's outputs, and the temporaries of a write it did not finish.
void remove_run_outputs(const fs::path& dir) {
  const std::string present = run_outputs_in(dir);
  std::vector<fs::path> doomed;
  for (const char* name : kRunOutputs) doomed.push_back(dir / name);
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    for (const char* output : kRunOutputs) {
      if (name.rfind(std::string(output) + ".tmp.", 0) == 0) doomed.push_back(entry.path());
    }
  }
  for (const fs::path& path : doomed) {
    fs::remove_all(path, ec);
    if (ec) throw UserError(path.string() + ": cannot remove the previous run's file (" + ec.message() + ")");
  }
  if (!present.empty()) spdlog::info("{}: removed the previous run ({})", dir.string(), present);
}

}  // namespace

void configure_console_logging(bool verbose) {
  auto logger = std::make_shared<spdlog::logger>("seqmatchnet", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_pattern(kPattern);
  logger->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  spdlog::set_default_logger(logger);
}

void RunFolder::check(const std::string& dir, RunFolderUse use) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (!fs::exists(status)) return;  // a new folder: nothing in the way
  if (!fs::is_directory(status)) throw UserError(dir + ": cannot create the output folder (a file has that name)");
  FolderLock::check_not_held(dir);
  refuse_contents(dir, use);
}

namespace {

// The constructor's steps up to the lock, as a function so that the lock can be a member.
FolderLock take(const std::string& dir, RunFolderUse use) {
  RunFolder::check(dir, use);  // refuses before anything in the folder changes
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw UserError(dir + ": cannot create the output folder (" + ec.message() + ")");
  }
  FolderLock lock(dir);
  // Again under the lock: another process may have finished a run here since the check.
  refuse_contents(dir, use);
  if (use == RunFolderUse::kOverwrite) remove_run_outputs(dir);
  return lock;
}

}  // namespace

RunFolder::RunFolder(std::string dir, RunFolderUse use) : dir_(std::move(dir)), lock_(take(dir_, use)) {
  auto sink = open_log_file(file("log.txt"));
  sink->set_pattern(kPattern);
  spdlog::default_logger()->sinks().push_back(sink);
}

RunFolder::~RunFolder() {
  auto& sinks = spdlog::default_logger()->sinks();
  if (!sinks.empty()) sinks.pop_back();
}

std::string RunFolder::file(const std::string& name) const { return (fs::path(dir_) / name).string(); }

void RunFolder::write_config(const std::string& yaml) const { write_text_file(file("config.yaml"), yaml); }

void RunFolder::write_metrics(const nlohmann::json& metrics) const {
  nlohmann::json out = metrics;
  if (!provenance_.is_null()) out["provenance"] = provenance_;
  write_text_file(file("metrics.json"), out.dump(2) + "\n");
}

}  // namespace seqmatchnet
