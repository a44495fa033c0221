#pragma once
// Rigid poses. T_A_B maps points from frame B into frame A: p_A = T_A_B * p_B. The camera pose
// of a frame is T_W_C (camera to world), the convention of TUM's groundtruth.txt.
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace kf {

using Pose = Eigen::Isometry3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// SE(3) exponential of a twist (rho, phi): rotation by the axis-angle phi and translation
// V(phi) * rho, as in Barfoot, "State Estimation for Robotics", eq. (7.86).
Pose se3_exp(const Vector6d& twist);
// The inverse of se3_exp.
Vector6d se3_log(const Pose& T);
// The fraction `alpha` of the motion T, taken in the Lie algebra: se3_exp(alpha * se3_log(T))
// (0: none, 1: T, 2: T twice; a constant velocity's motion over alpha times T's duration).
Pose pose_power(const Pose& T, double alpha);

// Rotation angle of T in radians, in [0, pi].
double rotation_angle_rad(const Pose& T);

// True when every coefficient is finite and the rotation block is orthonormal to `tolerance`.
bool is_valid_pose(const Pose& T, double tolerance = 1e-6);

// Re-orthonormalise the rotation block (after accumulating many small increments).
Pose orthonormalized(const Pose& T);

Pose pose_from_tum(double tx, double ty, double tz, double qx, double qy, double qz, double qw);

struct StampedPose {
  double timestamp_s = 0;
  Pose T_W_C = Pose::Identity();
};
using Trajectory = std::vector<StampedPose>;

}  // namespace kf
