#include "seqmatchnet/figures/distance_profile.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/plot/line_plot.h"

namespace seqmatchnet {

double DistanceProfile::centre(const std::vector<double>& profile, const std::vector<int64_t>& offsets) {
  const auto at = std::find(offsets.begin(), offsets.end(), 0);
  return profile.at(static_cast<size_t>(at - offsets.begin()));
}

double DistanceProfile::spread(const std::vector<double>& profile) {
  const auto [low, high] = std::minmax_element(profile.begin(), profile.end());
  return *high - *low;
}

namespace {

// Up to `count` entries of `frames` [n], evenly spaced, first and last included.
torch::Tensor evenly_spaced(const torch::Tensor& frames, int64_t count) {
  const int64_t n = frames.numel();
  if (n <= count) return frames;
  const torch::Tensor at = torch::linspace(0, static_cast<double>(n - 1), count, torch::kFloat64).round().to(torch::kInt64);
  return frames.index_select(0, at);
}

}  // namespace

DistanceProfile distance_profile(FrameEncoder model, const SplitData& split,
                                 const DistanceProfileOptions& options, const torch::Device& device) {
  torch::NoGradGuard no_grad;
  const int64_t L = options.seq_len, half = L / 2;
  const Traversal& reference = split.reference;
  const Traversal& query = split.query;
  const std::string what = choice_name(split.name) + " split";

  const torch::Tensor fitting_queries = torch::nonzero(centred_window_fits(query.seq_bounds, L)).flatten();
  if (fitting_queries.numel() == 0) {
    throw UserError(fmt::format("{}: no query frame has a centred window of {} frames", what, L));
  }
  const torch::Tensor queries = evenly_spaced(fitting_queries, std::max<int64_t>(options.max_queries, 1));
  const int64_t n_ref = reference.size();

  const torch::Tensor ref = embed_traversal_frames(model, reference, device);
  const torch::Tensor qry = embed_traversal_frames(model, query, device);
  const torch::Tensor on_device = queries.to(device);

  // Potential negatives [N_ref, K]: the reference window fits and the place is far enough away.
  const torch::Tensor far = torch::cdist(reference.positions, query.positions.index_select(0, queries)) >
                            options.negative_radius;
  const torch::Tensor allowed = (far & centred_window_fits(reference.seq_bounds, L).unsqueeze(1)).to(device);

  // frames[t][i, k]: single-frame distance of reference frame i to query frame queries[k] + t - L/2.
  std::vector<torch::Tensor> frames;
  for (int64_t t = 0; t < L; ++t) frames.push_back(frame_distance_matrix(ref, qry.index_select(0, on_device + (t - half))));
  const torch::Tensor sequence = sequence_distance_columns(ref, qry, window_starts(reference.seq_bounds, L).to(device),
                                                           on_device - half, L);

  const float inf = std::numeric_limits<float>::infinity();
  const int64_t k = std::min(options.negatives, n_ref);
  DistanceProfile profile;
  profile.seq_len = L;
  // The profile of the negatives nearest under `metric` [N_ref, K].
  const auto profile_of = [&](const torch::Tensor& metric, std::vector<double>* out) {
    const auto nearest = metric.masked_fill(allowed.logical_not(), inf).topk(k, 0, /*largest=*/false);
    const torch::Tensor negatives = std::get<1>(nearest);                     // [k, K]
    const torch::Tensor valid = torch::isfinite(std::get<0>(nearest));        // fewer candidates than k
    const double pairs = valid.sum().item<double>();
    for (int64_t t = 0; t < L; ++t) {
      const torch::Tensor rows = (negatives + (t - half)).clamp(0, n_ref - 1);  // exact where valid
      const torch::Tensor d = frames[static_cast<size_t>(t)].gather(0, rows).masked_select(valid);
      out->push_back(pairs > 0 ? d.sum().to(torch::kFloat64).item<double>() / pairs : 0.0);
    }
    profile.num_pairs = static_cast<int64_t>(pairs);
    profile.num_queries = valid.any(0).sum().item<int64_t>();
  };
  profile_of(frames[static_cast<size_t>(half)], &profile.single);
  profile_of(sequence, &profile.sequence);
  if (profile.num_pairs == 0) {
    throw UserError(fmt::format("{}: no reference frame is farther than the negative radius {} from any query", what,
                                options.negative_radius));
  }
  for (int64_t t = 0; t < L; ++t) profile.offsets.push_back(t - half);
  return profile;
}

void write_distance_profile(const std::string& path, const DistanceProfile& profile, const std::string& title,
                            plot::Size size) {
  std::vector<double> x(profile.offsets.begin(), profile.offsets.end());
  plot::LinePlotOptions options;
  options.title = fmt::format("{}: distance profile, L = {}", title, profile.seq_len);
  options.x_label = fmt::format("t - frame in the sequence (0 = centre); {} queries x {} hard negatives",
                                profile.num_queries, profile.num_queries > 0 ? profile.num_pairs / profile.num_queries : 0);
  options.y_label = "mean single-frame distance d(q_t, n_t)";
  options.size = size;
  // Room above the data for the legend, so that it never covers the profiles.
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto* v : {&profile.single, &profile.sequence}) {
    for (double y : *v) low = std::min(low, y), high = std::max(high, y);
  }
  const double span = std::max(high - low, 1e-3);
  options.y_range = {{low - 0.05 * span, high + 0.4 * span}};
  // Series 0 is blue and series 1 orange (figure.h's palette), the paper's colours.
  plot::write_line_plot(path,
                        {{"sequence-based negative mining", x, profile.sequence, false},
                         {"single-frame negative mining", x, profile.single, false}},
                        options);
}

}  // namespace seqmatchnet
