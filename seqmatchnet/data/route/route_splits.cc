#include "seqmatchnet/data/route/route_splits.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

constexpr int kGap = -1;  // a frame that belongs to no split
constexpr const char* kSplitNames[3] = {"train", "val", "test"};

double distance(const Matrix<double>& a, int64_t i, const Matrix<double>& b, int64_t j) {
  return std::hypot(a(i, 0) - b(j, 0), a(i, 1) - b(j, 1));
}

void check_shares(const RouteSplitShares& s, const std::string& option) {
  const bool valid = s.train >= 0 && s.val >= 0 && s.test >= 0 && std::abs(s.train + s.val + s.test - 100) < 1e-9;
  if (!valid) {
    throw UserError(fmt::format("{}: {:g},{:g},{:g}: expected train, val and test percentages >= 0 that sum to 100 "
                                "(e.g. 70,10,20)",
                                option, s.train, s.val, s.test));
  }
}

// Runs of equal `part` == k as [begin, end) pairs, and the longest run.
std::vector<int64_t> runs_of(const std::vector<int>& part, int k, int64_t* longest, int64_t* frames) {
  std::vector<int64_t> ranges;
  *longest = *frames = 0;
  const auto n = static_cast<int64_t>(part.size());
  for (int64_t i = 0; i < n;) {
    if (part[static_cast<size_t>(i)] != k) {
      ++i;
      continue;
    }
    int64_t e = i;
    while (e < n && part[static_cast<size_t>(e)] == k) ++e;
    ranges.push_back(i);
    ranges.push_back(e);
    *longest = std::max(*longest, e - i);
    *frames += e - i;
    i = e;
  }
  return ranges;
}

}  // namespace

RouteSplitShares parse_split_shares(const std::string& text, const std::string& option) {
  std::array<double, 3> v{};
  std::istringstream in(text);
  std::string item;
  size_t count = 0;
  bool numbers = true;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    try {
      if (count < 3) v[count] = std::stod(item, &used);
    } catch (const std::exception&) {
      numbers = false;
    }
    numbers = numbers && used == item.size() && !item.empty();
    ++count;
  }
  if (!numbers || count != 3) {
    throw UserError(option + ": '" + text + "': expected train, val and test percentages of the route's length, e.g. "
                    "70,10,20 (or none)");
  }
  const RouteSplitShares shares{v[0], v[1], v[2]};
  check_shares(shares, option);
  return shares;
}

RouteSplits split_by_distance(const Matrix<double>& reference, const Matrix<double>& query,
                              const RouteSplitShares& shares, double gap_metres, int64_t min_frames,
                              const std::string& reference_name, const std::string& query_name) {
  check_shares(shares, "splits");
  RouteSplits out;
  out.gap_metres = gap_metres;
  const int64_t n = reference.rows, m = query.rows;
  std::vector<double> along(static_cast<size_t>(n), 0.0);
  for (int64_t i = 1; i < n; ++i) {
    along[static_cast<size_t>(i)] = along[static_cast<size_t>(i - 1)] + distance(reference, i, reference, i - 1);
  }
  out.route_metres = n > 0 ? along.back() : 0.0;

  // Step 1 and 2: the stretch of each split, a gap at the start of each but the first non-empty one.
  const std::array<double, 3> share = {shares.train, shares.val, shares.test};
  std::array<RouteSplit*, 3> split = {&out.train, &out.val, &out.test};
  std::array<double, 3> from{}, to{};
  double at = 0;
  for (size_t k = 0; k < 3; ++k) {
    from[k] = at;
    at += out.route_metres * share[k] / 100;
    to[k] = k == 2 ? std::numeric_limits<double>::infinity() : at;
    split[k]->from_metres = from[k];
    split[k]->to_metres = std::min(at, out.route_metres);
  }
  std::array<bool, 3> gap_before{};
  bool seen = false;
  for (size_t k = 0; k < 3; ++k) {
    gap_before[k] = share[k] > 0 && seen;
    seen = seen || share[k] > 0;
  }
  std::vector<int> reference_part(static_cast<size_t>(n), kGap);
  for (int64_t i = 0; i < n; ++i) {
    const double s = along[static_cast<size_t>(i)];
    for (size_t k = 0; k < 3; ++k) {
      if (share[k] <= 0 || s >= to[k] || (k > 0 && s < from[k])) continue;
      reference_part[static_cast<size_t>(i)] = gap_before[k] && s < from[k] + gap_metres ? kGap : static_cast<int>(k);
      break;
    }
  }

  // Step 3: each query frame by its nearest reference frame, kept off other splits' frames.
  std::vector<int> query_part(static_cast<size_t>(m), kGap);
  for (int64_t j = 0; j < m; ++j) {
    int64_t nearest = -1;
    double nearest_distance = std::numeric_limits<double>::infinity();
    std::array<double, 3> closest{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::infinity()};
    for (int64_t i = 0; i < n; ++i) {
      const double d = distance(query, j, reference, i);
      if (d < nearest_distance) {
        nearest_distance = d;
        nearest = i;
      }
      const int p = reference_part[static_cast<size_t>(i)];
      if (p != kGap) closest[static_cast<size_t>(p)] = std::min(closest[static_cast<size_t>(p)], d);
    }
    if (nearest < 0) continue;
    const int p = reference_part[static_cast<size_t>(nearest)];
    if (p == kGap) continue;
    bool alone = true;
    for (int k = 0; k < 3; ++k) alone = alone && (k == p || closest[static_cast<size_t>(k)] >= gap_metres);
    if (alone) query_part[static_cast<size_t>(j)] = p;
  }

  for (size_t k = 0; k < 3; ++k) {
    if (share[k] <= 0) continue;
    int64_t longest_reference = 0, longest_query = 0;
    split[k]->reference = runs_of(reference_part, static_cast<int>(k), &longest_reference, &split[k]->reference_frames);
    split[k]->query = runs_of(query_part, static_cast<int>(k), &longest_query, &split[k]->query_frames);
    const bool reference_short = longest_reference < min_frames;
    if (reference_short || longest_query < min_frames) {
      throw UserError(fmt::format(
          "{}: the {} split ({:g} % of the {:.0f} m route{}) holds no {} consecutive frames (at most {}): give a longer "
          "drive, other --splits (e.g. 60,20,20), or --splits none",
          reference_short ? reference_name : query_name, kSplitNames[k], share[k], out.route_metres,
          gap_before[k] ? fmt::format(", less the {:g} m gap", gap_metres) : std::string(), min_frames,
          reference_short ? longest_reference : longest_query));
    }
  }
  return out;
}

}  // namespace seqmatchnet
