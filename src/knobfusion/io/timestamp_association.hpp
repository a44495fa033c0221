#pragma once
// Timestamp association, as the TUM RGB-D benchmark's associate.py: depth to colour frames (the
// dataset readers) and estimated to ground-truth poses (the evaluation).
#include <cstddef>
#include <vector>

#include "knobfusion/core/pose.hpp"

namespace kf {

inline constexpr double kDefaultMaxTimeDifferenceS = 0.02;

struct TimestampMatch {
  std::size_t first_index = 0;   // into the first list (the ground truth, by convention)
  std::size_t second_index = 0;  // into the second list (the estimate)
};

// associate.py's greedy matching: every pair (a, b) with |a - (b + offset)| < max_difference
// (strict) is a candidate; candidates are taken in increasing |difference| (ties by a, then
// b), each stamp at most once; the result is sorted by the first stamp. Both lists must be
// strictly increasing (as read_tum_trajectory guarantees); throws kf::Error otherwise or when
// max_difference_s is negative or not finite.
std::vector<TimestampMatch> associate_timestamps(
    const std::vector<double>& first_s, const std::vector<double>& second_s,
    double max_difference_s = kDefaultMaxTimeDifferenceS, double offset_s = 0.0);

// associate_timestamps() on the trajectories' stamps.
std::vector<TimestampMatch> associate_trajectories(
    const Trajectory& first, const Trajectory& second,
    double max_difference_s = kDefaultMaxTimeDifferenceS, double offset_s = 0.0);

std::vector<double> timestamps_of(const Trajectory& trajectory);

}  // namespace kf
