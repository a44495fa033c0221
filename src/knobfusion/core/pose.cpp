#include "knobfusion/core/pose.hpp"

#include <algorithm>
#include <cmath>

namespace kf {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
}  // namespace

Pose se3_exp(const Vector6d& twist) {
  const Eigen::Vector3d rho = twist.head<3>();
  const Eigen::Vector3d phi = twist.tail<3>();
  const double theta = phi.norm();
  const Eigen::Matrix3d Phi = skew(phi);
  Eigen::Matrix3d R, V;
  if (theta < 1e-10) {
    R = Eigen::Matrix3d::Identity() + Phi;
    V = Eigen::Matrix3d::Identity() + 0.5 * Phi;
  } else {
    const double a = std::sin(theta) / theta;
    const double b = (1.0 - std::cos(theta)) / (theta * theta);
    const double c = (1.0 - a) / (theta * theta);
    R = Eigen::Matrix3d::Identity() + a * Phi + b * Phi * Phi;
    V = Eigen::Matrix3d::Identity() + b * Phi + c * Phi * Phi;
  }
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = V * rho;
  return T;
}

Pose pose_power(const Pose& T, double alpha) {
  return se3_exp(alpha * se3_log(T));
}

Vector6d se3_log(const Pose& T) {
  const Eigen::AngleAxisd aa(T.linear());
  const Eigen::Vector3d phi = aa.angle() * aa.axis();
  const double theta = aa.angle();
  const Eigen::Matrix3d Phi = skew(phi);
  Eigen::Matrix3d V_inv;
  if (theta < 1e-10) {
    V_inv = Eigen::Matrix3d::Identity() - 0.5 * Phi;
  } else {
    const double half = 0.5 * theta;
    const double k = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
    V_inv = Eigen::Matrix3d::Identity() - 0.5 * Phi + k * Phi * Phi;
  }
  Vector6d out;
  out.head<3>() = V_inv * T.translation();
  out.tail<3>() = phi;
  return out;
}

double rotation_angle_rad(const Pose& T) {
  // Clamp: rounding can push the cosine marginally outside [-1, 1].
  const double c = std::clamp((T.linear().trace() - 1.0) * 0.5, -1.0, 1.0);
  return std::acos(c);
}

bool is_valid_pose(const Pose& T, double tolerance) {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = T.linear();
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < tolerance &&
         R.determinant() > 0;
}

Pose orthonormalized(const Pose& T) {
  Pose out = T;
  out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return out;
}

Pose pose_from_tum(double tx, double ty, double tz, double qx, double qy, double qz, double qw) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(tx, ty, tz);
  return T;
}

}  // namespace kf
