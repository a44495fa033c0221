#pragma once
// The frame loop: preprocess -> track -> allocate + fuse -> ray cast. One screen: the stages
// themselves live in tracking/ and backend/.
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/backend/map_backend.hpp"
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/frame.hpp"
#include "knobfusion/core/mesh.hpp"
#include "knobfusion/core/timer.hpp"
#include "knobfusion/map/map_file.hpp"
#include "knobfusion/pipeline/pipeline_config.hpp"
#include "knobfusion/tracking/icp_tracker.hpp"

namespace kf {

struct FrameResult {
  std::size_t index = 0;
  double timestamp_s = 0;
  Pose T_W_C = Pose::Identity();
  bool tracked = false;  // pose estimated (or given) and trusted
  bool fused = false;
  std::string skipped_reason;  // why the frame was not fused, empty when it was
  AllocationStats allocation;
  TrackingResult tracking;
  PreprocessStats preprocess;
};

class Pipeline {
 public:
  Pipeline(PipelineConfig config, const PinholeIntrinsics& K, std::unique_ptr<MapBackend> map,
           std::unique_ptr<IcpBackend> icp);

  // Processes one frame. ground_truth_T_W_C is used when the pose source is the ground truth
  // (and for the first pose when start_at_ground_truth).
  FrameResult process(const RgbdFrame& frame, const std::optional<Pose>& ground_truth_T_W_C);

  const PipelineConfig& config() const { return config_; }
  const Trajectory& trajectory() const { return trajectory_; }
  const StageTimings& timings() const { return timings_; }
  const RaycastResult& last_raycast() const { return raycast_; }
  bool has_model() const { return has_model_; }
  // Frames processed, those of a loaded map included.
  std::uint64_t frames_processed() const { return frames_; }
  MapBackend& map_backend() { return *map_; }
  IcpBackend& icp_backend() { return *icp_backend_; }
  // The mesh of the map (downloads device voxels first).
  Mesh extract_mesh();
  // Saves the map with the last pose (map/map_file.hpp); downloads device voxels first.
  void save_map(const std::string& path);
  // Loads a saved map and goes on from it: the next frame is tracked against the model ray
  // cast from `T_W_C` (default: the pose saved with the map). Returns the file's state.
  MapFileState load_map(const std::string& path, const std::optional<Pose>& T_W_C = {});
  // Ray casts the model from any pose (visible list of that view) and shades it.
  RgbaImage render_from(const Pose& T_W_C);

 private:
  Pose initial_estimate() const;
  void accept_pose(const Pose& T_W_C, double timestamp_s);
  void forget_motion();
  // The frame's colour as tracking and fusion use it (null without colour of the depth's size):
  // resampled at the depth's instant into aligned_color_ (align_color_time), or as loaded;
  // at_depth_time is false when it was taken at another instant and there was no last motion to
  // move it along (the frame is then tracked on depth alone).
  struct FrameColor {
    const ColorImage* image = nullptr;
    bool at_depth_time = true;
  };
  FrameColor frame_color(const RgbdFrame& frame, const DepthImage& depth);
  void fuse_and_cast(const DepthImage& depth, const ColorImage* color, const Pose& T_W_C,
                     FrameResult& result);
  // RGB-D tracking: the frame's intensity pyramid into intensity_ (false without colour or when
  // the tracker is depth-only), and against the model the reference's from raycast_.colors on
  // the frame's exposure scale.
  bool build_intensity(const ColorImage* color);
  // After a frame is fused: the next frame's photometric reference, this frame's intensity or
  // the model's colour sampled at raycast_ (icp.rgb_reference).
  void update_reference(const ColorImage* color, const Pose& T_W_C);
  void reference_from_model();

  PipelineConfig config_;
  PinholeIntrinsics K_;
  std::unique_ptr<MapBackend> map_;
  std::unique_ptr<IcpBackend> icp_backend_;
  IcpTracker tracker_;
  StageTimings timings_;
  Trajectory trajectory_;
  RaycastResult raycast_;
  DepthPyramid pyramid_;
  // The photometric term's images: this frame's, and the reference's (the last fused frame's or
  // the model's) with its pose.
  // Per colour channel (icp.rgb_channels: luma alone, or red, green and blue).
  std::array<IntensityPyramid, 3> intensity_, reference_intensity_;
  bool has_intensity_ = false;
  std::optional<Pose> reference_T_W_C_;
  bool has_model_ = false;
  Pose last_good_T_W_C_ = Pose::Identity();
  // The good pose before last_good_T_W_C_, for the motion prior; only set when the two are
  // consecutive frames (a failed or skipped frame in between resets it).
  std::optional<Pose> previous_good_T_W_C_;
  // The two poses' depth timestamps: the last frame-to-frame motion's duration.
  double last_good_timestamp_s_ = 0, previous_good_timestamp_s_ = 0;
  ColorImage aligned_color_;  // frame_color's resampled colour
  bool last_frame_accepted_ = false;
  double last_timestamp_s_ = 0;
  std::uint64_t frames_ = 0;  // frames processed, those of a loaded map included
};

}  // namespace kf
