#pragma once
// Frame-to-model ICP tracking (KinectFusion / InfiniTAM v2's depth tracker): coarse-to-fine
// over the depth pyramid, the coarsest levels solving rotation only, Levenberg-Marquardt steps
// with rejection of a step that raises the error, and a quality check of the result.
#include <string>
#include <utility>
#include <vector>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/backend/raycast_types.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/shared/icp.h"
#include "knobfusion/tracking/depth_pyramid.hpp"
#include "knobfusion/tracking/intensity_pyramid.hpp"

namespace kf {

// shared/icp.h's KF_ICP_ROBUST_* as a type (the values are those constants).
enum class RobustKernel : int {
  kNone = KF_ICP_ROBUST_NONE,
  kHuber = KF_ICP_ROBUST_HUBER,
  kTukey = KF_ICP_ROBUST_TUKEY
};

// What the photometric term compares the frame with (docs/tracking.md, "The reference"): the
// previous tracked frame's intensity, or the model's colour at the ray cast from the previous
// pose (the map's fused colour, so the term ties each frame to the map as ICP does).
enum class RgbReference { kFrame, kModel };

struct IcpTrackerConfig {
  int num_levels = 5;
  int rotation_only_levels = 3;  // the coarsest ones
  // Iterations per level, [0] = finest. Missing entries repeat the last one.
  std::vector<int> iterations = {4, 6, 8, 10, 10};
  // Squared-distance gate, linear in the level from coarsest to finest. The paper's (and
  // InfiniTAM v2's) 0.01 -> 0.002 m^2 lets 4.5 cm outliers into the finest level; a 1 cm gate
  // there took fr1/xyz from 2.26 to 1.67 cm ATE (docs/tracking.md).
  float dist_sq_coarse_m2 = 0.01f;
  float dist_sq_fine_m2 = 0.0001f;
  float max_normal_angle_deg = 45.f;  // >= 180: no normal gate
  bool interpolate_points = true;
  bool interpolate_normals = true;
  // Robust weights of the residuals (IRLS); the kernel's scale c is linear in the level like
  // the distance gate. kNone: plain least squares (InfiniTAM v2).
  RobustKernel robust_kernel = RobustKernel::kNone;
  float robust_coarse_m = 0.05f;
  float robust_fine_m = 0.01f;
  // Depth weight (1 - (z - near) / (far - near))^2 (InfiniTAM v3); far <= near: off.
  float depth_weight_near_m = 0.0f;
  float depth_weight_far_m = 0.0f;
  // Inverse-variance weight of the Kinect depth noise, 1 up to this depth (m); 0: off.
  // Far readings are noisier (sigma ~ z^2) and warped; down-weighting them is worth ~0.2 cm
  // ATE on fr1/xyz at no cost.
  float noise_ref_depth_m = 1.5f;
  double termination = 1e-3;  // stop a level when |xi| falls below this
  // Levenberg-Marquardt damping at the start of each level, divided by 10 after an accepted
  // step and multiplied by 10 after a rejected one (InfiniTAM: 1); 0 starts as Gauss-Newton.
  double lm_initial_lambda = 1.0;
  // Trust region: one iteration moves at most this far (frame-to-frame motion of a hand-held
  // camera is a few cm and degrees; a longer step is a badly constrained direction). The
  // rotation's default is 0.05 rad.
  double iteration_max_translation_m = 0.05;
  double iteration_max_rotation_deg = 2.864788975654116;
  // Quality gates: a frame that fails one is reported and not fused. They are evaluated at
  // the final estimate with unweighted terms, no normal gate and this distance gate (the
  // paper's finest one, looser than the solve's: Kinect noise at 3-4 m exceeds 1 cm, and
  // whether a frame agrees with the map should not depend on how tightly the solve gates).
  float quality_dist_sq_m2 = 0.002f;
  double min_inlier_ratio = 0.15;
  double max_residual_rms_m = 0.03;
  double min_condition = 1e-7;  // smallest / largest eigenvalue of the 6x6 system
  // A frame whose estimate moved further than this from its initial pose fails.
  double frame_max_translation_m = 0.3;
  double frame_max_rotation_deg = 30.0;
  // The depth-only system is reported degenerate (frames.csv) when its eigenvalue ratio is
  // below this: some motion is barely constrained by the geometry (a wall, a floor, a corridor).
  double degenerate_condition = 1e-3;

  // RGB-D tracking (--track rgbd): the photometric term of shared/photometric.h against the
  // reference (rgb_reference), added to ICP's as
  //   E = mean ICP r^2 + rgb_weight * mean photometric r^2
  // on the levels rgb_first_level .. rgb_levels - 1 (0 is the finest). Needs colour at the
  // depth's size; a frame without it is tracked on depth alone.
  bool use_color = false;
  RgbReference rgb_reference = RgbReference::kFrame;
  double rgb_weight = 3e-3;  // m^2 per squared intensity unit (intensity in [0, 1])
  int rgb_levels = 5;
  int rgb_first_level = 0;
  // lm_initial_lambda on the levels with the photometric term: the joint minimum there lies
  // ~2 mm from where the coarser level left the estimate (docs/tracking.md), and less damping
  // reaches it in fewer iterations.
  double rgb_lm_initial_lambda = 0.1;
  // A level with the photometric term ends once an LM step is shorter than this (|xi|, m and
  // rad), and takes that step unchecked, as InfiniTAM's tracker ends: ICP's own end (below
  // `termination`, the last step dropped) re-evaluates the joint cost only to confirm steps
  // too short to matter. 0: ICP's end there too.
  double rgb_termination = 4e-3;
  float rgb_max_abs_residual = 0.3f;  // an intensity difference beyond this is an outlier
  // Huber scale of the intensity residual (IRLS weights, shared/photometric.h); 0: off.
  float rgb_huber = 0.0f;
  // |grad I| per pixel, in the frame's own image and in the reference where the frame's point
  // lands: flatter texture carries no term (and costs nothing: intensity_pyramid's selected).
  float rgb_min_gradient = 0.02f;
  bool rgb_normalize_exposure = true;  // intensity_pyramid.hpp's normalize_exposure
  // 1: the photometric term on luma; 3: on red, green and blue, a term per channel and pixel,
  // all of them pooled in the one mean that rgb_weight weighs (each channel normalised alone).
  int rgb_channels = 1;
};

// The photometric inputs of one frame: its intensity pyramid (the depth pyramid's levels) and
// the reference's (the previous tracked frame's or the model's, seen from pose T_W_V with the
// same camera).
struct PhotometricFrames {
  const IntensityPyramid* frame = nullptr;
  const IntensityPyramid* reference = nullptr;
  Pose T_W_V = Pose::Identity();
  // With rgb_channels = 3: frame and reference above hold red, these green and blue (frame,
  // reference), seen from the same pose.
  std::vector<std::pair<const IntensityPyramid*, const IntensityPyramid*>> more_channels = {};
};

struct TrackingResult {
  Pose T_W_C = Pose::Identity();
  bool ok = false;
  std::string failure;  // why not ok
  double inlier_ratio = 0;
  double residual_rms_m = 0;
  double condition = 0;           // eigenvalue ratio of the system the estimate was gated on
  double icp_condition = 0;       // of the depth-only system at the estimate
  bool depth_degenerate = false;  // icp_condition < degenerate_condition
  long photometric_terms = 0;     // in the finest photometric solve (0: depth only)
  long solve_matches = 0;         // matches of nonzero weight in the accepted finest-level system
  int iterations = 0;
};

class IcpTracker {
 public:
  IcpTracker(IcpTrackerConfig config, IcpBackend& backend);

  // Aligns `frame` to the model maps `model` (cast from model.T_W_C), starting at T_init; with
  // `rgb` (and config().use_color) jointly with the photometric term.
  TrackingResult track(const DepthPyramid& frame, const RaycastResult& model, const Pose& T_init,
                       const PhotometricFrames* rgb = nullptr);

  const IcpTrackerConfig& config() const { return config_; }

 private:
  void build_model_pyramid(const RaycastResult& model);
  IcpPassSettings pass_settings(int level, int levels) const;
  // The settings of the quality check's pass at the final estimate (see quality_dist_sq_m2).
  IcpPassSettings quality_settings(const IcpPassSettings& finest) const;
  IcpLevelData level_data(const DepthPyramid& frame, const RaycastResult& model, int level) const;
  // Levenberg-Marquardt at one level from T_good, which ends at the last accepted estimate;
  // returns the match count of the accepted system (0 when none was accepted).
  // With `photometric`, the joint system (joint_equations); rgb_good is then the photometric
  // system at the accepted estimate.
  long solve_level(const IcpLevelData& data, const std::vector<PhotometricLevelData>* photometric,
                   const IcpPassSettings& pass, int iterations, Pose& T_good, int& iterations_done,
                   NormalEquations& rgb_good);
  // One per colour channel (rgb.frame's and the more_channels').
  std::vector<PhotometricLevelData> photometric_data(const DepthPyramid& frame,
                                                     const PhotometricFrames& rgb, int level) const;
  kf_photometric_params photometric_params() const;
  // `joint`: the system the condition gate reads (the ICP one alone when null).
  void check_quality(const NormalEquations& eq, const NormalEquations* joint, long valid_pixels,
                     const Pose& T_init, TrackingResult& result) const;

  IcpTrackerConfig config_;
  IcpBackend& backend_;
  std::vector<Image<Float4>> model_points_, model_normals_;  // per level; [0] aliases input
};

// "none", "huber", "tukey" (the CLI's and the JSON's names); parse throws kf::Error otherwise.
// Throws kf::Error naming the first setting out of its range.
void validate(const IcpTrackerConfig& config);

std::string robust_kernel_name(RobustKernel kernel);
RobustKernel parse_robust_kernel(const std::string& name);
// "frame", "model"; parse throws kf::Error otherwise.
std::string rgb_reference_name(RgbReference reference);
RgbReference parse_rgb_reference(const std::string& name);

// The joint system  H_icp / n_icp + w H_rgb / n_rgb  (likewise g and the costs): the mean
// squared residuals of both terms, so that w does not depend on how many pixels each has.
// count is ICP's. The photometric system is left out when it has no terms.
NormalEquations joint_equations(const NormalEquations& icp, const NormalEquations& photometric,
                                double rgb_weight);

// Solves (H + lambda diag(H)) xi = -g over all 6 DoF or the rotation block only; returns false
// when the system is singular.
bool solve_damped(const NormalEquations& eq, double lambda, bool rotation_only, Vector6d& xi);

// Scales xi down so that neither its translation nor its rotation exceeds the limit.
void limit_step(Vector6d& xi, double max_translation_m, double max_rotation_rad);

}  // namespace kf
