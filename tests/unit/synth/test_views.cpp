// The default trajectories see enough geometry for point-to-plane ICP in all 6 DoF.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "knobfusion/synth/renderer.hpp"
#include "knobfusion/synth/scene_library.hpp"
#include "knobfusion/synth/synthetic_options.hpp"
#include "knobfusion/synth/trajectories.hpp"

namespace kf::synth {
namespace {

using Eigen::Vector3d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Condition number of the point-to-plane ICP normal matrix, made unit-free as in Gelfand et al.,
// "Geometrically stable sampling for the ICP algorithm" (3DIM 2003): points centred on their
// centroid and scaled by their mean distance to it, rows [(p x n)^T, n^T]. A single plane gives
// three zero eigenvalues (infinite condition); a well-constrained view is of order 10.
double icp_condition(const PinholeIntrinsics& K, const RenderedFrame& frame) {
  std::vector<Vector3d> points, normals;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const float z = frame.depth_m.at(u, v);
      if (z == 0) continue;
      points.push_back(K.backproject(u, v, z).cast<double>());
      normals.push_back(frame.normals_C->at(u, v).cast<double>());
    }
  }
  Vector3d centroid = Vector3d::Zero();
  for (const auto& p : points) centroid += p / points.size();
  double scale = 0;
  for (const auto& p : points) scale += (p - centroid).norm() / points.size();
  Matrix6d C = Matrix6d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Named, not a temporary inside the comma initialiser: GCC 12 with AVX2 reports a false
    // -Warray-bounds on the temporary cross product there.
    const Vector3d moment = ((points[i] - centroid) / scale).cross(normals[i]);
    Eigen::Matrix<double, 6, 1> row;
    row.head<3>() = moment;
    row.tail<3>() = normals[i];
    C += row * row.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(C / points.size());
  return eigen.eigenvalues().maxCoeff() / std::max(eigen.eigenvalues().minCoeff(), 1e-300);
}

RenderedFrame render_with_normals(const Scene& scene, const PinholeIntrinsics& K,
                                  const Pose& T_W_C) {
  RenderOptions options;
  options.with_normals = true;
  return render_frame(scene, K, T_W_C, options);
}

TEST(Views, EveryDefaultViewConstrainsIcpInAllSixDof) {
  const Scene scene = make_scene("room");
  const PinholeIntrinsics K = default_synthetic_intrinsics().downsampled(4);  // 80 x 60
  std::vector<Trajectory> trajectories = {orbit_trajectory(360), handheld_trajectory(300, 1),
                                          handheld_trajectory(300, 2)};
  double worst = 0;
  for (const auto& trajectory : trajectories) {
    for (std::size_t i = 0; i < trajectory.size(); i += 10) {
      const RenderedFrame frame = render_with_normals(scene, K, trajectory[i].T_W_C);
      int valid = 0;
      for (float z : frame.depth_m.pixels()) valid += z > 0;
      EXPECT_EQ(valid, K.width * K.height);
      worst = std::max(worst, icp_condition(K, frame));
    }
  }
  std::cout << "worst ICP condition number over the default views: " << worst << "\n";
  EXPECT_LT(worst, 100.0);
}

TEST(Views, ConditionNumberDetectsDegenerateViews) {
  const Scene scene = make_scene("room");
  const PinholeIntrinsics K = default_synthetic_intrinsics().downsampled(4);
  // Facing the bare +x wall above the cabinet from 1 m: nothing but one plane in view.
  const Pose one_plane = look_at({1.0, -0.6, 2.0}, {2.0, -0.6, 2.0});
  EXPECT_GT(icp_condition(K, render_with_normals(scene, K, one_plane)), 1e6);
  // Floor and the bare -y wall: sliding along their common line is unobservable.
  const Pose two_planes = look_at({1.2, -0.5, 0.5}, {1.2, -1.5, 0.2});
  EXPECT_GT(icp_condition(K, render_with_normals(scene, K, two_planes)), 1e6);
}

}  // namespace
}  // namespace kf::synth
