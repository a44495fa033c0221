#pragma once
// The map-file flags of `run` and `serve`: --save-map, --load-map, --initial-pose.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "knobfusion/core/pose.hpp"

namespace kf::cli {

struct MapFlags {
  std::string save_map, load_map;
  std::vector<double> initial_pose;  // tx ty tz qx qy qz qw (TUM order), with load_map

  // `when_saved` completes the --save-map help: "at the end", "on shutdown ...".
  void add_to(CLI::App* app, const std::string& when_saved);
  // Throws kf::Error for --initial-pose without --load-map or a non-unit quaternion.
  std::optional<Pose> start_pose() const;
};

}  // namespace kf::cli
