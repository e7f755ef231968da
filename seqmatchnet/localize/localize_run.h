#pragma once
// `seqmatchnet localize`'s loop: frames one at a time through the localiser, each row written as
// soon as it is made (row_writer.h), until the frames end or a stop is requested (SIGINT,
// SIGTERM: common/stop_request.h; the frame in hand is finished and written first).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/localize/frame_feed.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/row_writer.h"

namespace seqmatchnet {

// UserError before anything is written when the query cannot be localised against `map`:
// images for a map of descriptors made elsewhere ("--images: the map was built from descriptors
// made elsewhere: give --descriptors"), or descriptors [M, D] of another D than the map takes
// ("q.npy: 512-D descriptors, the map takes 2048-D").
void check_query_images(const MapManifest& map, const std::string& source);
void check_query_rows(const MapManifest& map, const torch::Tensor& descriptors, const std::string& file);

struct LocalizeSummary {
  int64_t frames = 0;     // rows written
  int64_t skipped = 0;    // of them, frames that could not be read
  int64_t accepted = 0;   // of them, accepted matches
  int64_t tracked = 0;    // of them, frames scored by tracking
  bool stopped = false;   // a stop request ended the run before its frames did
  std::vector<double> latency_ms;  // per localised frame

  // "1800 frames (0 skipped): 1432 accepted, 1770 tracked; latency median 1.21 ms, 95th
  // percentile 2.03 ms"
  std::string line() const;
};

// The frames of `feed`, each through `localizer` (localize_image, or skip for an unreadable one)
// into `writer`. Progress when the count is known up front.
LocalizeSummary localize_feed(Localizer& localizer, FrameFeed& feed, RowWriter& writer);

// Rows of `descriptors` [M, D] float32 (the map's input dimension) as frames, named `names` [M]
// (or by row number when empty); `seq_bounds` [M, 2] int64 (undefined: one sequence): a bound
// restarts the window; `times` [M] float64 seconds or undefined.
LocalizeSummary localize_rows(Localizer& localizer, const torch::Tensor& descriptors, const torch::Tensor& seq_bounds,
                              const torch::Tensor& times, const std::vector<std::string>& names, RowWriter& writer);

}  // namespace seqmatchnet
