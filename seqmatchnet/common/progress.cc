#include "seqmatchnet/common/progress.h"

#include <cstdio>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace seqmatchnet {

namespace {
// Without a terminal (CI, a log file) one line every this many seconds.
constexpr double kLogInterval = 10.0;
// On a terminal, redraw at most this often.
constexpr double kRedrawInterval = 0.2;

std::string format_duration(double seconds) {
  const int64_t s = static_cast<int64_t>(seconds + 0.5);
  return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60) : fmt::format("{:02}:{:02}", s / 60, s % 60);
}
}  // namespace

Progress::Progress(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      // A log quieter than info draws no bar either: the workers of a data-parallel job other
      // than rank 0 share rank 0's terminal.
      terminal_(::isatty(STDERR_FILENO) != 0 && spdlog::default_logger_raw()->should_log(spdlog::level::info)),
      start_(std::chrono::steady_clock::now()), last_render_(start_) {}

Progress::~Progress() {
  if (!finished_ && terminal_ && done_ > 0) std::fputc('\n', stderr);
}

void Progress::advance(int64_t n, const std::string& note) {
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_render_).count();
  if (since >= (terminal_ ? kRedrawInterval : kLogInterval)) {
    last_render_ = now;
    render(false, note);
  }
}

void Progress::finish(const std::string& note) {
  if (finished_) return;
  finished_ = true;
  render(true, note);
}

void Progress::render(bool final_line, const std::string& note) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  const double share = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const std::string text = fmt::format("{} {}/{} {} [{} < {}, {:.1f} {}/s] {}", label_, done_, total_, unit_,
                                       format_duration(elapsed), format_duration(eta), rate, unit_, note);
  if (!terminal_) {
    spdlog::info("{}", text);
    return;
  }
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(share * kWidth);
  const std::string bar = std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kWidth - filled), '.');
  std::fprintf(stderr, "\r\033[K%s |%s| %3d%% %s", label_.c_str(), bar.c_str(), static_cast<int>(share * 100),
               text.substr(label_.size() + 1).c_str());
  if (final_line) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace seqmatchnet
