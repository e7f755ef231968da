// Online localisation equals the offline definition: the mean order-aligned distance of the
// trailing query window against the map window ending at each frame, with the border rule.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <limits>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/online_localizer.h"
#include "seqmatchnet/model/transform.h"

namespace seqmatchnet {
namespace {

// Score of map frame e for the query frames q[t - w + 1 .. t], by loops: the window ending at
// e if it fits in e's sequence, else the first one that does, else +inf.
float naive_score(const torch::Tensor& map, const torch::Tensor& bounds, const torch::Tensor& query, int64_t t,
                  int64_t w, int64_t e) {
  const int64_t start = bounds[e][0].item<int64_t>(), end = bounds[e][1].item<int64_t>();
  if (start + w - 1 >= end) return std::numeric_limits<float>::infinity();
  const int64_t last = std::max(e, start + w - 1);
  double sum = 0;
  for (int64_t l = 0; l < w; ++l) sum += (query[t - l] - map[last - l]).norm().item<double>();
  return static_cast<float>(sum / w);
}

TEST(OnlineLocalizer, EqualsTheNaiveTrailingWindowScoreIncludingBoundsAndWarmUp) {
  torch::manual_seed(3);
  const int64_t n = 40, d = 8, L = 5;
  const torch::Tensor map = l2_normalise(torch::randn({n, d}));
  // Map sequences [0, 17), [17, 20) (shorter than L), [20, 40).
  torch::Tensor bounds = torch::empty({n, 2}, torch::kLong);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t s = i < 17 ? 0 : i < 20 ? 17 : 20, e = i < 17 ? 17 : i < 20 ? 20 : 40;
    bounds[i][0] = s;
    bounds[i][1] = e;
  }
  const torch::Tensor query = l2_normalise(torch::randn({9, d}));
  OnlineLocalizer localizer(map, bounds, L);
  for (int64_t t = 0; t < query.size(0); ++t) {
    const OnlineMatch m = localizer.localize(query[t], 3);
    const int64_t w = std::min<int64_t>(t + 1, L);
    EXPECT_EQ(m.window, w);
    for (int64_t e = 0; e < n; ++e) {
      const float expected = naive_score(map, bounds, query, t, w, e);
      const float got = localizer.scores()[e].item<float>();
      if (std::isinf(expected)) {
        EXPECT_TRUE(std::isinf(got)) << "t=" << t << " e=" << e;
      } else {
        EXPECT_NEAR(got, expected, 1e-5) << "t=" << t << " e=" << e;
      }
    }
    // The returned matches are the K smallest scores, ascending.
    const auto [best, where] = torch::topk(localizer.scores(), 3, 0, /*largest=*/false);
    EXPECT_TRUE(torch::allclose(m.distances, best));
    EXPECT_LE(m.distances[0].item<float>(), m.distances[2].item<float>());
  }
}

TEST(OnlineLocalizer, FindsTheMapStretchTheQueryDrivesAndRestartsAfterReset) {
  torch::manual_seed(4);
  const int64_t n = 200, d = 16, L = 5;
  const torch::Tensor map = l2_normalise(torch::randn({n, d}));
  OnlineLocalizer localizer(map, single_sequence_bounds(n), L);
  // The query revisits map frames 50..59 with noise large enough to fool single frames sometimes.
  for (int64_t t = 0; t < 10; ++t) {
    const torch::Tensor frame = l2_normalise(map[50 + t] + 0.3 * torch::randn({d}));
    const OnlineMatch m = localizer.localize(frame, 1);
    if (t >= L - 1) {
      EXPECT_EQ(m.indices[0].item<int64_t>(), 50 + t) << "t=" << t;
    }
  }
  localizer.reset();
  const OnlineMatch first = localizer.localize(map[120], 1);
  EXPECT_EQ(first.window, 1);
  EXPECT_EQ(first.indices[0].item<int64_t>(), 120);
  EXPECT_NEAR(first.distances[0].item<float>(), 0.0f, 1e-3);
}

TEST(OnlineLocalizer, RejectsAFrameOfTheWrongDimension) {
  const torch::Tensor map = l2_normalise(torch::randn({10, 4}));
  OnlineLocalizer localizer(map, single_sequence_bounds(10), 3);
  EXPECT_THROW(localizer.localize(torch::ones({5}), 1), UserError);
  EXPECT_THROW(OnlineLocalizer(map, single_sequence_bounds(10), 0), UserError);
}

}  // namespace
}  // namespace seqmatchnet
