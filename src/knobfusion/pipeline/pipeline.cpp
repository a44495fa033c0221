#include "knobfusion/pipeline/pipeline.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"
#include "knobfusion/map/mesh_extraction.hpp"
#include "knobfusion/pipeline/render.hpp"
#include "knobfusion/tracking/color_time_alignment.hpp"
#include "knobfusion/tracking/motion_model.hpp"

namespace kf {

Pipeline::Pipeline(PipelineConfig config, const PinholeIntrinsics& K,
                   std::unique_ptr<MapBackend> map, std::unique_ptr<IcpBackend> icp)
    : config_(std::move(config)),
      K_(K),
      map_(std::move(map)),
      icp_backend_(std::move(icp)),
      tracker_(config_.icp, *icp_backend_) {}

FrameResult Pipeline::process(const RgbdFrame& frame,
                              const std::optional<Pose>& ground_truth_T_W_C) {
  Stopwatch total;
  ++frames_;
  last_timestamp_s_ = frame.timestamp_s;
  FrameResult result;
  result.index = frame.index;
  result.timestamp_s = frame.timestamp_s;
  result.T_W_C = last_good_T_W_C_;
  const auto skip = [&](std::string reason) {
    result.skipped_reason = std::move(reason);
    forget_motion();  // the next frame is not the one after the last good pose
    trajectory_.push_back({frame.timestamp_s, result.T_W_C});
    return result;
  };

  DepthImage depth;
  {
    ScopedStageTimer t(timings_, "preprocess");
    result.preprocess = preprocess_depth(frame.depth_m, config_.preprocess, depth);
  }
  const double valid_fraction = static_cast<double>(result.preprocess.valid_pixels) /
                                static_cast<double>(std::max<std::size_t>(depth.size(), 1));
  if (valid_fraction < config_.min_valid_fraction)
    return skip(fmt::format("only {:.1f}% of the depth is valid", 100 * valid_fraction));

  has_intensity_ = false;
  const FrameColor frame_rgb = frame_color(frame, depth);
  const ColorImage* color = frame_rgb.image;
  // Pose: ground truth, the first frame's start, or ICP against the last ray cast.
  if (config_.pose_source == PoseSource::kGroundTruth ||
      (!has_model_ && config_.start_at_ground_truth)) {
    if (!ground_truth_T_W_C) return skip("no ground-truth pose for this frame");
    if (!is_valid_pose(*ground_truth_T_W_C, 1e-4))
      return skip("the ground-truth pose is not a valid rigid transform");
    result.T_W_C = *ground_truth_T_W_C;
    result.tracked = true;
  } else if (!has_model_) {
    result.tracked = true;  // the first frame defines the world frame
  } else {
    ScopedStageTimer t(timings_, "track");
    build_depth_pyramid(depth, K_, config_.icp.num_levels, pyramid_);
    PhotometricFrames rgb{&intensity_[0], &reference_intensity_[0],
                          reference_T_W_C_.value_or(Pose::Identity())};
    for (int c = 1; c < config_.icp.rgb_channels; ++c)
      rgb.more_channels.push_back({&intensity_[c], &reference_intensity_[c]});
    const bool with_rgb = build_intensity(color) && reference_T_W_C_ && frame_rgb.at_depth_time;
    result.tracking =
        tracker_.track(pyramid_, raycast_, initial_estimate(), with_rgb ? &rgb : nullptr);
    result.tracked = result.tracking.ok;
    if (!result.tracked) return skip("tracking failed: " + result.tracking.failure);
    result.T_W_C = result.tracking.T_W_C;
  }
  // The tracker checks its estimate already; this guards every path into the map.
  if (!is_valid_pose(result.T_W_C, 1e-4)) {
    result.tracked = false;
    result.T_W_C = last_good_T_W_C_;
    return skip("the pose is not a valid rigid transform");
  }
  fuse_and_cast(depth, color, result.T_W_C, result);
  accept_pose(result.T_W_C, frame.timestamp_s);
  update_reference(color, result.T_W_C);
  trajectory_.push_back({frame.timestamp_s, result.T_W_C});
  timings_.add("frame", total.elapsed_ms());
  return result;
}

Pipeline::FrameColor Pipeline::frame_color(const RgbdFrame& frame, const DepthImage& depth) {
  if (!frame.color || frame.color->width() != depth.width() ||
      frame.color->height() != depth.height())
    return {};
  if (!config_.align_color_time || !frame.color_timestamp_s) return {&*frame.color, true};
  const double offset_s = *frame.color_timestamp_s - frame.timestamp_s;
  if (offset_s == 0) return {&*frame.color, true};
  // Without the last frame-to-frame motion there is nothing to move the colour along.
  if (!previous_good_T_W_C_) return {&*frame.color, false};
  ScopedStageTimer t(timings_, "color_time");
  align_color_to_depth_time(
      *frame.color, depth, K_,
      color_pose_in_depth_frame(*previous_good_T_W_C_, last_good_T_W_C_,
                                last_good_timestamp_s_ - previous_good_timestamp_s_, offset_s),
      aligned_color_);
  return {&aligned_color_, true};
}

bool Pipeline::build_intensity(const ColorImage* color) {
  has_intensity_ = config_.icp.use_color && color != nullptr;
  if (!has_intensity_) return false;
  const IcpTrackerConfig& icp = config_.icp;
  constexpr ColorChannel kRgb[3] = {ColorChannel::kRed, ColorChannel::kGreen, ColorChannel::kBlue};
  for (int c = 0; c < icp.rgb_channels; ++c) {
    const ColorChannel channel = icp.rgb_channels == 1 ? ColorChannel::kLuma : kRgb[c];
    const ExposureMap exposure =
        build_intensity_pyramid(*color, icp.num_levels, intensity_[c], icp.rgb_normalize_exposure,
                                icp.rgb_min_gradient, channel);
    // The model's colour on the frame's scale (build_intensity_pyramid says why not its own).
    if (icp.rgb_reference == RgbReference::kModel && reference_T_W_C_)
      build_intensity_pyramid(raycast_.colors, icp.num_levels, reference_intensity_[c], exposure,
                              icp.rgb_min_gradient, channel);
  }
  return true;
}

void Pipeline::update_reference(const ColorImage* color, const Pose& T_W_C) {
  if (!config_.icp.use_color) return;
  if (config_.icp.rgb_reference == RgbReference::kModel) {
    reference_from_model();
  } else if (has_intensity_ || build_intensity(color)) {
    std::swap(intensity_, reference_intensity_);
    reference_T_W_C_ = T_W_C;
  } else {
    reference_T_W_C_.reset();
  }
}

void Pipeline::reference_from_model() {
  ScopedStageTimer t(timings_, "model_color");
  // Its pyramid is built with the next frame's, on that frame's exposure scale (build_intensity).
  map_->sample_model_colors(raycast_);
  reference_T_W_C_ = raycast_.T_W_C;
}

Pose Pipeline::initial_estimate() const {
  if (!previous_good_T_W_C_ || config_.motion_prior == 0.0) return last_good_T_W_C_;
  return extrapolate_pose(*previous_good_T_W_C_, last_good_T_W_C_, config_.motion_prior);
}

void Pipeline::accept_pose(const Pose& T_W_C, double timestamp_s) {
  if (last_frame_accepted_) {
    previous_good_T_W_C_ = last_good_T_W_C_;
    previous_good_timestamp_s_ = last_good_timestamp_s_;
  } else {
    previous_good_T_W_C_.reset();
  }
  last_good_T_W_C_ = T_W_C;
  last_good_timestamp_s_ = timestamp_s;
  last_frame_accepted_ = true;
}

void Pipeline::forget_motion() {
  previous_good_T_W_C_.reset();
  last_frame_accepted_ = false;
}

void Pipeline::fuse_and_cast(const DepthImage& depth, const ColorImage* color, const Pose& T_W_C,
                             FrameResult& result) {
  const MapFrame map_frame{&depth, config_.fuse_color ? color : nullptr, K_, T_W_C};
  {
    ScopedStageTimer t(timings_, "allocate");
    result.allocation = map_->allocate(map_frame);
  }
  if (config_.backend.combined) {
    ScopedStageTimer t(timings_, "combined");
    map_->integrate_and_cast(map_frame, raycast_);
  } else {
    {
      ScopedStageTimer t(timings_, "fuse");
      map_->integrate(map_frame);
    }
    {
      ScopedStageTimer t(timings_, "raycast");
      map_->raycast(K_, T_W_C, config_.raycast, raycast_);
    }
  }
  result.fused = true;
  has_model_ = true;
}

Mesh Pipeline::extract_mesh() {
  map_->sync_to_host();
  return kf::extract_mesh(map_->map());
}

void Pipeline::save_map(const std::string& path) {
  map_->sync_to_host();
  kf::save_map(path, map_->map(),
               {last_good_T_W_C_, last_timestamp_s_, frames_, map_->allocator().visible_slots()});
}

MapFileState Pipeline::load_map(const std::string& path, const std::optional<Pose>& T_W_C) {
  if (T_W_C && !is_valid_pose(*T_W_C, 1e-4))
    throw Error("the initial pose is not a rigid transform");
  const MapFileState state = kf::load_map(path, map_->map());
  map_->sync_to_device();
  const Pose start = T_W_C.value_or(state.T_W_C);
  // The model the next frame is tracked against, as after the saved frame was fused: cast
  // through that frame's visible blocks (another pose: the blocks in its view).
  if (T_W_C || state.visible_slots.empty()) {
    map_->select_visible(K_, start);
  } else {
    map_->restore_visible(state.visible_slots);
  }
  map_->raycast(K_, start, config_.raycast, raycast_);
  has_model_ = map_->map().allocated_blocks() > 0;
  last_good_T_W_C_ = start;
  forget_motion();
  reference_T_W_C_.reset();  // no previous frame's colour: the next frame tracks on depth
  if (config_.icp.use_color && config_.icp.rgb_reference == RgbReference::kModel && has_model_)
    reference_from_model();  // the loaded map's own colour is a reference already
  frames_ = state.frames;
  last_timestamp_s_ = state.timestamp_s;
  return state;
}

RgbaImage Pipeline::render_from(const Pose& T_W_C) {
  RaycastResult view;
  map_->select_visible(K_, T_W_C);
  map_->raycast(K_, T_W_C, config_.raycast, view);
  return render_shaded(view);
}

}  // namespace kf
