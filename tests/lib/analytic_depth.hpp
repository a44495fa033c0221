#pragma once
// Exact depth of tiny analytic scenes (a sphere before a wall), for map tests that must not
// depend on the synthetic-scene module.
#include <cmath>
#include <optional>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"

namespace kf::test {

struct SphereAndWall {
  Eigen::Vector3d centre_W{0.0, 0.0, 1.5};
  double radius_m = 0.3;
  double wall_z_W = 2.5;  // the plane z = wall_z_W, facing -z
  bool with_sphere = true;
  // Optional second sphere: breaks the rotational symmetry about the first one's axis, so
  // that the scene constrains all six degrees of freedom (for tracking tests).
  std::optional<std::pair<Eigen::Vector3d, double>> second_sphere;

  static std::optional<double> hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                          const Eigen::Vector3d& centre, double radius) {
    const Eigen::Vector3d oc = o - centre;
    const double b = oc.dot(d), c = oc.squaredNorm() - radius * radius;
    const double disc = b * b - c;
    if (disc < 0) return std::nullopt;
    const double t = -b - std::sqrt(disc);
    if (t <= 0) return std::nullopt;
    return t;
  }

  // Distance along the unit ray (o, d) to the first hit.
  std::optional<double> hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    std::optional<double> best;
    if (d.z() > 1e-9) {
      const double t = (wall_z_W - o.z()) / d.z();
      if (t > 0) best = t;
    }
    auto keep = [&](std::optional<double> t) {
      if (t && (!best || *t < *best)) best = t;
    };
    if (with_sphere) keep(hit_sphere(o, d, centre_W, radius_m));
    if (second_sphere) keep(hit_sphere(o, d, second_sphere->first, second_sphere->second));
    return best;
  }

  // Exact signed distance to the nearest surface, > 0 in free space.
  double sdf(const Eigen::Vector3d& p_W) const {
    double s = wall_z_W - p_W.z();
    if (with_sphere) s = std::min(s, (p_W - centre_W).norm() - radius_m);
    if (second_sphere) s = std::min(s, (p_W - second_sphere->first).norm() - second_sphere->second);
    return s;
  }

  DepthImage render(const PinholeIntrinsics& K, const Pose& T_W_C) const {
    DepthImage depth(K.width, K.height, 0.f);
    for (int y = 0; y < K.height; ++y)
      for (int x = 0; x < K.width; ++x) {
        const Eigen::Vector3d ray_C = K.backproject(x, y, 1.f).cast<double>().normalized();
        const Eigen::Vector3d d_W = T_W_C.linear() * ray_C;
        if (const auto t = hit(T_W_C.translation(), d_W))
          depth.at(x, y) = static_cast<float>(*t * ray_C.z());
      }
    return depth;
  }
};

inline PinholeIntrinsics test_intrinsics() {
  return {160, 120, 131.25f, 131.25f, 79.5f, 59.5f};
}

}  // namespace kf::test
