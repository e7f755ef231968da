#include "seqmatchnet/localize/track_scorer.h"

#include <algorithm>
#include <limits>

#include <Eigen/Core>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/match/velocity.h"

namespace seqmatchnet {

TrackScorer::TrackScorer(torch::Tensor map, const torch::Tensor& map_bounds, int64_t seq_len,
                         const std::vector<double>& velocities)
    : map_(map.to(torch::kCPU, torch::kFloat32).contiguous()),
      bounds_(map_bounds.to(torch::kCPU, torch::kLong).contiguous()),
      seq_len_(seq_len) {
  if (seq_len_ < 1) throw UserError("seq_len: expected at least 1, got " + std::to_string(seq_len_));
  check_velocities(velocities, "", "velocities");
  for (int64_t w = 1; w <= seq_len_; ++w) {
    std::vector<std::vector<int64_t>> slopes;
    for (const SlopeWindow& slope : slope_windows(velocities, w)) {
      // As the OnlineLocalizer: the newest frame pairs with e, the one of age l with e - shift[l].
      const int64_t back = slope.offsets.back();
      std::vector<int64_t> shift;
      for (int64_t l = 0; l < w; ++l) shift.push_back(back - slope.offsets[static_cast<size_t>(w - 1 - l)]);
      reach_ = std::max(reach_, back);
      slopes.push_back(std::move(shift));
    }
    shifts_.push_back(std::move(slopes));
  }
}

torch::Tensor TrackScorer::scores(const torch::Tensor& recent, int64_t lo, int64_t hi) const {
  const int64_t n = map_.size(0), w = recent.size(0), c = hi - lo;
  if (w < 1 || w > seq_len_) throw std::logic_error("TrackScorer: window of " + std::to_string(w) + " frames");
  if (lo < 0 || hi > n || c < 1) throw std::logic_error("TrackScorer: frames outside the map");
  const std::vector<std::vector<int64_t>>& slopes = shifts_[static_cast<size_t>(w - 1)];
  const int64_t* bounds = bounds_.data_ptr<int64_t>();
  // Each candidate's window end per slope (-1 where it does not fit), and the map frames read.
  std::vector<int64_t> source(slopes.size() * static_cast<size_t>(c), -1);
  int64_t first = n, last = -1;
  for (size_t s = 0; s < slopes.size(); ++s) {
    const int64_t back = slopes[s].back();
    for (int64_t e = lo; e < hi; ++e) {
      const int64_t first_fit = bounds[2 * e] + back;
      if (first_fit >= bounds[2 * e + 1]) continue;
      const int64_t src = std::min(std::max(e, first_fit), n - 1);
      source[s * static_cast<size_t>(c) + static_cast<size_t>(e - lo)] = src;
      first = std::min(first, src - back);
      last = std::max(last, src);
    }
  }
  const float inf = std::numeric_limits<float>::infinity();
  torch::Tensor out = torch::full({c}, inf, torch::kFloat32);
  if (last < 0) return out;
  // The [w, S] frame distances, on this thread: a product this small waits longer for BLAS's
  // threads (on a busy robot CPU, milliseconds) than it computes.
  const int64_t width = last + 1 - first, dim = map_.size(1);
  const torch::Tensor rows = recent.to(torch::kFloat32).contiguous();
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor> q(rows.data_ptr<float>(), w, dim);
  const Eigen::Map<const RowMajor> r(map_.data_ptr<float>() + first * dim, width, dim);
  RowMajor distances = q * r.transpose();
  distances = (2.0f - 2.0f * distances.array()).max(0.0f).sqrt().matrix();  // as unit_distance_from_dot
  const float* d = distances.data();
  float* o = out.data_ptr<float>();
  for (size_t s = 0; s < slopes.size(); ++s) {
    const std::vector<int64_t>& shift = slopes[s];
    for (int64_t j = 0; j < c; ++j) {
      const int64_t src = source[s * static_cast<size_t>(c) + static_cast<size_t>(j)];
      if (src < 0) continue;
      float sum = d[src - first];
      for (int64_t l = 1; l < w; ++l) sum += d[l * width + src - shift[static_cast<size_t>(l)] - first];
      o[j] = std::min(o[j], sum / static_cast<float>(w));
    }
  }
  return out;
}

}  // namespace seqmatchnet
