// Calibration: the threshold at a target precision, exact on a small example, and on the real
// Nordland frames one stretch's threshold holds its precision on another.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>
#include <memory>

#include "seqmatchnet/data/io/tensor_io.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/localize/calibration.h"
#include "seqmatchnet/localize/localizer.h"
#include "seqmatchnet/localize/map_bundle.h"
#include "seqmatchnet/model/transform.h"
#include "tests/support/nordland_descriptors.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace {

TEST(Calibration, TheLargestThresholdAtTheTargetPrecision) {
  // Sorted by confidence: right, right, wrong, right, wrong; a sixth frame has no confidence.
  const torch::Tensor confidence = torch::tensor({0.4, 0.1, 0.5, 0.2, 0.3, std::numeric_limits<double>::infinity()}, torch::kFloat64);
  const torch::Tensor correct = torch::tensor({true, true, false, true, false, true});
  const OperatingPoint p75 = threshold_at_precision(confidence, correct, 5, 0.75);
  EXPECT_DOUBLE_EQ(p75.threshold, 0.4);  // 3 of 4 right
  EXPECT_DOUBLE_EQ(p75.precision, 0.75);
  EXPECT_DOUBLE_EQ(p75.recall, 3.0 / 5);
  EXPECT_EQ(p75.accepted, 4);
  const OperatingPoint p80 = threshold_at_precision(confidence, correct, 5, 0.8);
  EXPECT_DOUBLE_EQ(p80.threshold, 0.2);
  EXPECT_DOUBLE_EQ(p80.recall, 2.0 / 5);
  EXPECT_EQ(threshold_at_precision(confidence, correct, 5, 1.0).threshold, 0.2);
  // The most confident match wrong: no threshold reaches precision 1.
  const torch::Tensor wrong_first = torch::tensor({false, true, true, true, true, true});
  EXPECT_LT(threshold_at_precision(confidence.slice(0, 1, 6), wrong_first.slice(0, 0, 5), 5, 1.0).threshold, 0);
}

// Nordland, summer the map (raw patch-normalised descriptors, L = 5, radius 2 frames), winter
// the robot: calibrated on winter frames 100..899, the accepted matches of frames 900..1799 have
// the target precision within 0.05.
TEST(Calibration, OneStretchsThresholdHoldsItsPrecisionOnAnother) {
  auto map = std::make_shared<LoadedMap>();
  torch::Tensor summer = test::nordland_patchnorm("summer");
  torch::Tensor winter = test::nordland_patchnorm("winter");
  map->descriptors = l2_normalise_(summer);
  l2_normalise_(winter);
  const int64_t n = map->descriptors.size(0);
  map->positions = torch::arange(n, torch::kFloat64).unsqueeze(1);
  map->seq_bounds = single_sequence_bounds(n);
  for (int64_t i = 0; i < n; ++i) map->names.push_back(std::to_string(i));
  map->dir = "summer";
  MapManifest& m = map->manifest;
  m.input.kind = MapInputKind::kDescriptors;
  m.input.dim = m.dim = map->descriptors.size(1);
  m.seq_len = 5;
  m.frames = n;
  m.position_dims = 1;
  m.radius = 2;

  const auto stretch = [&](int64_t begin, int64_t end) {
    CalibrationDrive d;
    d.embedded = winter.slice(0, begin, end);
    d.positions = torch::arange(begin, end, torch::kFloat64).unsqueeze(1);
    d.seq_bounds = single_sequence_bounds(end - begin);
    for (int64_t i = begin; i < end; ++i) d.names.push_back(std::to_string(i));
    d.source = "winter " + std::to_string(begin) + ".." + std::to_string(end);
    return d;
  };
  const CalibrationDrive calibration = stretch(100, 900), test_drive = stretch(900, 1800);
  const double target = 0.95;
  for (const SearchMode search : {SearchMode::kGlobal, SearchMode::kTrack}) {
    const MapCalibration c = calibrate(map, calibration, search, target);
    ASSERT_GE(c.threshold, 0) << choice_name(search);
    EXPECT_GE(c.precision, target);
    EXPECT_GT(c.recall, 0.2) << choice_name(search);
    // The other stretch, localised as `localize` would with that threshold.
    LocalizerOptions o;
    o.search = search;
    o.threshold = c.threshold;
    Localizer localizer(map, o);
    int64_t accepted = 0, right = 0;
    for (int64_t j = 0; j < test_drive.embedded.size(0); ++j) {
      const torch::Tensor row = test_drive.embedded[j].contiguous();
      const LocalizedFrame f = localizer.localize_embedded(row.data_ptr<float>(), row.size(0), test_drive.names[j]);
      if (!f.accepted) continue;
      ++accepted;
      right += std::abs(f.reference - (900 + j)) <= 2 ? 1 : 0;
    }
    ASSERT_GT(accepted, 100) << choice_name(search);
    const double precision = static_cast<double>(right) / static_cast<double>(accepted);
    std::printf("--search %s: threshold %.4f (calibration precision %.3f, recall %.3f); other stretch: %lld of 900 "
                "accepted, precision %.3f\n",
                choice_name(search).c_str(), c.threshold, c.precision, c.recall, static_cast<long long>(accepted),
                precision);
    EXPECT_GE(precision, target - 0.05) << choice_name(search);
  }
}

}  // namespace
}  // namespace seqmatchnet
