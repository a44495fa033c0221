#include "knobfusion/io/timestamp_association.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

void require_strictly_increasing(const std::vector<double>& stamps_s, const char* which) {
  for (std::size_t i = 0; i < stamps_s.size(); ++i) {
    if (!std::isfinite(stamps_s[i]))
      throw Error(fmt::format("association: {} timestamp {} is not finite", which, i));
    if (i > 0 && stamps_s[i] <= stamps_s[i - 1])
      throw Error(
          fmt::format("association: {} timestamps not strictly increasing at index {}", which, i));
  }
}

struct Candidate {
  double difference_s;
  std::size_t first;
  std::size_t second;
  // associate.py sorts (diff, a, b) tuples; with sorted lists index order is stamp order.
  bool operator<(const Candidate& o) const {
    return std::tie(difference_s, first, second) < std::tie(o.difference_s, o.first, o.second);
  }
};

}  // namespace

std::vector<TimestampMatch> associate_timestamps(const std::vector<double>& first_s,
                                                 const std::vector<double>& second_s,
                                                 double max_difference_s, double offset_s) {
  if (!std::isfinite(max_difference_s) || max_difference_s < 0)
    throw Error(
        fmt::format("association: max difference {} s must be finite and >= 0", max_difference_s));
  if (!std::isfinite(offset_s)) throw Error("association: time offset is not finite");
  require_strictly_increasing(first_s, "first");
  require_strictly_increasing(second_s, "second");

  // Candidates of stamp a lie near b = a - offset. The search window is twice as wide as
  // needed so that rounding cannot lose a pair; the exact test below is associate.py's.
  std::vector<Candidate> candidates;
  const double window_s = 2 * max_difference_s;
  for (std::size_t i = 0; i < first_s.size(); ++i) {
    const double centre_s = first_s[i] - offset_s;
    auto it = std::lower_bound(second_s.begin(), second_s.end(), centre_s - window_s);
    for (; it != second_s.end() && *it <= centre_s + window_s; ++it) {
      const double difference_s = std::abs(first_s[i] - (*it + offset_s));
      if (difference_s < max_difference_s)
        candidates.push_back({difference_s, i, static_cast<std::size_t>(it - second_s.begin())});
    }
  }
  std::sort(candidates.begin(), candidates.end());

  std::vector<bool> first_used(first_s.size(), false), second_used(second_s.size(), false);
  std::vector<TimestampMatch> matches;
  for (const Candidate& c : candidates) {
    if (first_used[c.first] || second_used[c.second]) continue;
    first_used[c.first] = second_used[c.second] = true;
    matches.push_back({c.first, c.second});
  }
  // Each first stamp occurs at most once, so sorting by it alone equals sorting the pairs.
  std::sort(matches.begin(), matches.end(), [](const TimestampMatch& a, const TimestampMatch& b) {
    return a.first_index < b.first_index;
  });
  return matches;
}

std::vector<double> timestamps_of(const Trajectory& trajectory) {
  std::vector<double> out;
  out.reserve(trajectory.size());
  for (const StampedPose& p : trajectory) out.push_back(p.timestamp_s);
  return out;
}

std::vector<TimestampMatch> associate_trajectories(const Trajectory& first,
                                                   const Trajectory& second,
                                                   double max_difference_s, double offset_s) {
  return associate_timestamps(timestamps_of(first), timestamps_of(second), max_difference_s,
                              offset_s);
}

}  // namespace kf
