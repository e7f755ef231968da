#include "seqmatchnet/localize/localize_run.h"

#include <algorithm>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/common/stop_request.h"

namespace seqmatchnet {

namespace {

// One run's rows: each written, counted and shown as it comes.
class RowTally {
 public:
  RowTally(RowWriter& writer, int64_t frames) : writer_(writer), progress_("localizing", frames, "frames") {}

  void add(const LocalizedFrame& row) {
    writer_.write(row);
    ++s_.frames;
    if (row.state == LocalizerState::kSkipped) {
      ++s_.skipped;
    } else {
      s_.accepted += row.accepted ? 1 : 0;
      s_.tracked += row.search == SearchMode::kTrack ? 1 : 0;
      s_.latency_ms.push_back(row.latency_ms);
    }
    progress_.advance(1);
  }

  LocalizeSummary finish() {
    s_.stopped = stop_requested();
    progress_.finish();
    return s_;
  }

 private:
  RowWriter& writer_;
  Progress progress_;
  LocalizeSummary s_;
};

}  // namespace

void check_query_images(const MapManifest& map, const std::string& source) {
  if (map.input.kind == MapInputKind::kDescriptors) {
    throw UserError("--images " + source + ": the map was built from descriptors made elsewhere: give --descriptors");
  }
}

void check_query_rows(const MapManifest& map, const torch::Tensor& descriptors, const std::string& file) {
  if (descriptors.dim() != 2 || descriptors.size(1) != map.input.dim) {
    throw UserError(fmt::format("{}: {}-D descriptors, the map takes {}-D", file, descriptors.dim() == 2 ? descriptors.size(1) : 0,
                                map.input.dim));
  }
}

std::string LocalizeSummary::line() const {
  std::string s = fmt::format("{} frames ({} skipped): {} accepted, {} tracked", frames, skipped, accepted, tracked);
  if (!latency_ms.empty()) {
    std::vector<double> sorted = latency_ms;
    std::sort(sorted.begin(), sorted.end());
    s += fmt::format("; latency median {:.2f} ms, 95th percentile {:.2f} ms", sorted[sorted.size() / 2],
                     sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)]);
  }
  return s + (stopped ? " (stopped by a signal)" : "");
}

LocalizeSummary localize_feed(Localizer& localizer, FrameFeed& feed, RowWriter& writer) {
  RowTally tally(writer, feed.known_frames());
  ArrivedFrame frame;
  while (feed.next(frame)) {
    tally.add(frame.image.empty() ? localizer.skip(frame.name, frame.time, frame.error)
                                  : localizer.localize_image(frame.image, frame.name, frame.time));
  }
  return tally.finish();
}

LocalizeSummary localize_rows(Localizer& localizer, const torch::Tensor& descriptors, const torch::Tensor& seq_bounds,
                              const torch::Tensor& times, const std::vector<std::string>& names, RowWriter& writer) {
  const torch::Tensor rows = descriptors.to(torch::kCPU, torch::kFloat32).contiguous();
  const int64_t m = rows.size(0), d = rows.size(1);
  const torch::Tensor bounds = seq_bounds.defined() ? seq_bounds.to(torch::kCPU, torch::kLong).contiguous() : torch::Tensor();
  const torch::Tensor t = times.defined() ? times.to(torch::kCPU, torch::kFloat64).contiguous() : torch::Tensor();
  RowTally tally(writer, m);
  for (int64_t j = 0; j < m && !stop_requested(); ++j) {
    if (j > 0 && bounds.defined() && bounds.data_ptr<int64_t>()[2 * j] == j) localizer.reset();
    const std::string name = names.empty() ? std::to_string(j) : names[static_cast<size_t>(j)];
    const double time = t.defined() ? t.data_ptr<double>()[j] : LocalizedFrame::kNan;
    tally.add(localizer.localize_descriptor(rows.data_ptr<float>() + j * d, d, name, time));
  }
  return tally.finish();
}

}  // namespace seqmatchnet
