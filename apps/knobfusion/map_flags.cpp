#include "map_flags.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>

#include "knobfusion/core/error.hpp"

namespace kf::cli {

void MapFlags::add_to(CLI::App* app, const std::string& when_saved) {
  app->add_option(
      "--save-map", save_map,
      "write the map (and the last pose) to this file " + when_saved + " (docs/map_format.md)");
  app->add_option("--load-map", load_map,
                  "start from a saved map, tracking from its last pose (or --initial-pose)")
      ->check(CLI::ExistingFile);
  app->add_option("--initial-pose", initial_pose,
                  "with --load-map: the pose to go on from, tx ty tz qx qy qz qw (TUM order)")
      ->expected(7);
}

std::optional<Pose> MapFlags::start_pose() const {
  if (initial_pose.empty()) return std::nullopt;
  if (load_map.empty()) throw Error("--initial-pose is the pose to go on from a --load-map map");
  const std::vector<double>& p = initial_pose;
  const Eigen::Vector4d q(p[3], p[4], p[5], p[6]);
  if (!q.allFinite() || std::abs(q.norm() - 1.0) > 1e-3)
    throw Error(fmt::format("--initial-pose: the quaternion ({}, {}, {}, {}) is not of unit length",
                            p[3], p[4], p[5], p[6]));
  return pose_from_tum(p[0], p[1], p[2], p[3], p[4], p[5], p[6]);
}

}  // namespace kf::cli
