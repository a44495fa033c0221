#pragma once
// Absolute trajectory error as the TUM RGB-D benchmark's evaluate_ate.py: associate the
// timestamps, rigidly align the estimated positions to the ground truth (no scale), and take
// statistics of the translational differences.
#include <vector>

#include "knobfusion/core/pose.hpp"
#include "knobfusion/eval/error_stats.hpp"
#include "knobfusion/io/timestamp_association.hpp"

namespace kf {

struct AteOptions {
  double max_difference_s = kDefaultMaxTimeDifferenceS;
  double offset_s = 0.0;  // added to the estimate's stamps for the association
};

struct AteResult {
  ErrorStats translation_m;
  Pose T_gt_est = Pose::Identity();     // maps estimated positions onto the ground truth
  std::vector<TimestampMatch> matches;  // first = ground truth, second = estimate
  std::vector<double> errors_m;         // |p_gt - T_gt_est * p_est| per match
};

// Throws kf::Error when no timestamp overlaps, when fewer than 3 pairs are associated, or when
// the associated positions are degenerate (collinear) for the alignment.
AteResult compute_ate(const Trajectory& ground_truth, const Trajectory& estimate,
                      const AteOptions& options = {});

}  // namespace kf
