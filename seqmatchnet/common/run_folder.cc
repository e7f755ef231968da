#include "seqmatchnet/common/run_folder.h"

#include <filesystem>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {
constexpr const char* kPattern = "[%Y-%m-%d %H:%M:%S] [%l] %v";
}

void configure_console_logging(bool verbose) {
  auto logger = std::make_shared<spdlog::logger>("seqmatchnet", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_pattern(kPattern);
  logger->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  spdlog::set_default_logger(logger);
}

RunFolder::RunFolder(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_)) {
    throw UserError(dir_ + ": cannot create the output folder (" + ec.message() + ")");
  }
  auto sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file("log.txt"), /*truncate=*/false);
  sink->set_pattern(kPattern);
  spdlog::default_logger()->sinks().push_back(sink);
}

RunFolder::~RunFolder() {
  auto& sinks = spdlog::default_logger()->sinks();
  if (!sinks.empty()) sinks.pop_back();
}

std::string RunFolder::file(const std::string& name) const { return (std::filesystem::path(dir_) / name).string(); }

void RunFolder::write_config(const std::string& yaml) const { write_text_file(file("config.yaml"), yaml); }

void RunFolder::write_metrics(const nlohmann::json& metrics) const {
  nlohmann::json out = metrics;
  if (!provenance_.is_null()) out["provenance"] = provenance_;
  write_text_file(file("metrics.json"), out.dump(2) + "\n");
}

}  // namespace seqmatchnet
