#pragma once
// Every setting of a SLAM run in one plain struct (supereight's default_parameters, as data):
// printed into the run report, settable from the CLI and from a JSON config file.
#include <string>

#include "knobfusion/backend/raycast_types.hpp"
#include "knobfusion/map/map_config.hpp"
#include "knobfusion/pipeline/backend_config.hpp"
#include "knobfusion/pipeline/preprocess.hpp"
#include "knobfusion/tracking/icp_tracker.hpp"

namespace kf {

enum class PoseSource { kTracking, kGroundTruth };

struct PipelineConfig {
  MapConfig map;
  PreprocessConfig preprocess;
  IcpTrackerConfig icp;
  RaycastSettings raycast;
  PoseSource pose_source = PoseSource::kTracking;
  bool start_at_ground_truth = false;  // first pose from the ground truth instead of identity
  bool fuse_color = false;
  BackendConfig backend;
  // Frames with fewer valid depth readings than this fraction are skipped as corrupt.
  double min_valid_fraction = 0.05;
  // Initial estimate of ICP: the last pose moved on by this fraction of the last frame-to-frame
  // motion (0 = the last pose, InfiniTAM; 1 = constant velocity). See tracking/motion_model.hpp.
  double motion_prior = 0.0;
  // Resample each colour image at its depth's instant along the last frame-to-frame motion
  // (tracking/color_time_alignment.hpp), where the frame's colour has a timestamp of its own.
  bool align_color_time = true;
};

}  // namespace kf
