#pragma once
// Relative pose error for a fixed delta, as the TUM RGB-D benchmark's evaluate_rpe.py with
// --fixed_delta: for every estimated pose i, j is the estimated pose closest to
// t_i + delta (or to frame i + delta); the pair is dropped when j is the last estimated pose
// (evaluate_rpe.py's end-of-trajectory rule) or when the ground-truth poses closest to t_i or
// t_j are further than max_difference_s away.
#include <cstddef>
#include <vector>

#include "knobfusion/core/pose.hpp"
#include "knobfusion/eval/error_stats.hpp"
#include "knobfusion/io/timestamp_association.hpp"

namespace kf {

enum class RpeDeltaUnit { kSeconds, kFrames };

// Which relative error pose E is measured. Both give the same rotation angle (the two are
// conjugate); the translations differ when the rotations do.
enum class RpeErrorOrder {
  // E = (G_i^-1 G_j)^-1 (P_i^-1 P_j): the TUM RGB-D paper's definition (Sturm et al. 2012,
  // eq. 2) and evo's.
  kPaper,
  // E = (P_j^-1 P_i)^-1 (G_j^-1 G_i) = (P_i^-1 P_j)(G_i^-1 G_j)^-1: what evaluate_rpe.py's
  // ominus() chain computes.
  kTumScript,
};

struct RpeOptions {
  double delta = 1.0;  // seconds, or a whole number of frames
  RpeDeltaUnit unit = RpeDeltaUnit::kSeconds;
  // evaluate_rpe.py uses twice the median ground-truth interval here, which is 0.02 s for
  // TUM's 100 Hz ground truth; tum_rpe_max_difference_s() computes that rule.
  double max_difference_s = kDefaultMaxTimeDifferenceS;
  RpeErrorOrder order = RpeErrorOrder::kPaper;
};

struct RpePair {
  std::size_t est_i = 0, est_j = 0;  // indices into the estimate
  std::size_t gt_i = 0, gt_j = 0;    // indices into the ground truth
  double translation_m = 0;          // |translation of E|
  double rotation_rad = 0;           // rotation angle of E
};

struct RpeResult {
  ErrorStats translation_m;
  ErrorStats rotation_deg;
  std::vector<RpePair> pairs;
};

// Throws kf::Error on a non-positive or non-finite delta (or a fractional frame delta), and
// when fewer than 2 pairs remain (evaluate_rpe.py's limit), e.g. when delta exceeds the
// estimate's duration or the trajectories do not overlap.
RpeResult compute_rpe(const Trajectory& ground_truth, const Trajectory& estimate,
                      const RpeOptions& options = {});

// evaluate_rpe.py's ground-truth time tolerance: 2 x the median interval of the ground truth.
double tum_rpe_max_difference_s(const Trajectory& ground_truth);

// evaluate_rpe.py's find_closest_index(): a binary search that keeps the first index found
// with a strictly smaller |sorted[k] - t| (so ties resolve exactly as there).
std::size_t find_closest_index(const std::vector<double>& sorted, double t);

// Rotation angle in [0, pi] from atan2(|vee(R - R^T)| / 2, (trace R - 1) / 2): the same angle
// as evaluate_rpe.py's arccos((trace - 1) / 2) but accurate near 0 and pi.
double rotation_angle_accurate_rad(const Eigen::Matrix3d& R);

}  // namespace kf
