#include "knobfusion/tracking/icp_tracker.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>

#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

// A setting that must be a finite number > 0 (or >= 0 with allow_zero).
void require_positive(double value, const char* name, bool allow_zero = false) {
  if (!std::isfinite(value) || value < 0 || (!allow_zero && value == 0))
    throw Error(fmt::format("ICP setting {} = {} must be finite and {} 0", name, value,
                            allow_zero ? ">=" : ">"));
}

}  // namespace

void validate(const IcpTrackerConfig& c) {
  if (c.num_levels < 1) throw Error(fmt::format("ICP setting num_levels = {} < 1", c.num_levels));
  if (c.rotation_only_levels < 0)
    throw Error(fmt::format("ICP setting rotation_only_levels = {} < 0", c.rotation_only_levels));
  for (int n : c.iterations)
    if (n < 0) throw Error(fmt::format("ICP setting iterations holds {} (< 0)", n));
  require_positive(c.dist_sq_coarse_m2, "dist_sq_coarse_m2");
  require_positive(c.dist_sq_fine_m2, "dist_sq_fine_m2");
  require_positive(c.termination, "termination", true);
  require_positive(c.lm_initial_lambda, "lm_initial_lambda", true);
  require_positive(c.rgb_lm_initial_lambda, "rgb_lm_initial_lambda", true);
  require_positive(c.rgb_termination, "rgb_termination", true);
  require_positive(c.iteration_max_translation_m, "iteration_max_translation_m");
  require_positive(c.iteration_max_rotation_deg, "iteration_max_rotation_deg");
  require_positive(c.quality_dist_sq_m2, "quality_dist_sq_m2");
  require_positive(c.frame_max_translation_m, "frame_max_translation_m");
  require_positive(c.frame_max_rotation_deg, "frame_max_rotation_deg");
  require_positive(c.degenerate_condition, "degenerate_condition", true);
  require_positive(c.rgb_weight, "rgb_weight", true);
  require_positive(c.rgb_max_abs_residual, "rgb_max_abs_residual");
  require_positive(c.rgb_huber, "rgb_huber", true);
  require_positive(c.rgb_min_gradient, "rgb_min_gradient", true);
  if (c.rgb_levels < 0) throw Error(fmt::format("ICP setting rgb_levels = {} < 0", c.rgb_levels));
  if (c.rgb_first_level < 0)
    throw Error(fmt::format("ICP setting rgb_first_level = {} < 0", c.rgb_first_level));
  if (c.rgb_channels != 1 && c.rgb_channels != 3)
    throw Error(fmt::format("ICP setting rgb_channels = {} is neither 1 (luma) nor 3 (RGB)",
                            c.rgb_channels));
}

IcpTracker::IcpTracker(IcpTrackerConfig config, IcpBackend& backend)
    : config_(std::move(config)), backend_(backend) {
  validate(config_);
  if (config_.iterations.empty()) config_.iterations = {1};
}

std::string robust_kernel_name(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::kHuber:
      return "huber";
    case RobustKernel::kTukey:
      return "tukey";
    case RobustKernel::kNone:
      break;
  }
  return "none";
}

RobustKernel parse_robust_kernel(const std::string& name) {
  for (RobustKernel k : {RobustKernel::kNone, RobustKernel::kHuber, RobustKernel::kTukey})
    if (robust_kernel_name(k) == name) return k;
  throw Error(fmt::format("unknown robust kernel '{}' (expected none, huber or tukey)", name));
}

std::string rgb_reference_name(RgbReference reference) {
  return reference == RgbReference::kModel ? "model" : "frame";
}

RgbReference parse_rgb_reference(const std::string& name) {
  for (RgbReference r : {RgbReference::kFrame, RgbReference::kModel})
    if (rgb_reference_name(r) == name) return r;
  throw Error(fmt::format("unknown photometric reference '{}' (expected frame or model)", name));
}

void limit_step(Vector6d& xi, double max_translation_m, double max_rotation_rad) {
  const double t = xi.head<3>().norm() / max_translation_m;
  const double r = xi.tail<3>().norm() / max_rotation_rad;
  const double worst = std::max(t, r);
  if (worst > 1.0) xi /= worst;
}

NormalEquations joint_equations(const NormalEquations& icp, const NormalEquations& photometric,
                                double rgb_weight) {
  NormalEquations out;
  out.count = icp.count;
  if (icp.count > 0) {
    const double s = 1.0 / static_cast<double>(icp.count);
    out.H = s * icp.H;
    out.g = s * icp.g;
    out.weighted_sq_residual = s * icp.weighted_sq_residual;
    out.sq_residual = s * icp.sq_residual;
  }
  if (photometric.count > 0 && rgb_weight > 0) {
    const double s = rgb_weight / static_cast<double>(photometric.count);
    out.H += s * photometric.H;
    out.g += s * photometric.g;
    out.weighted_sq_residual += s * photometric.weighted_sq_residual;
    out.sq_residual += s * photometric.sq_residual;
  }
  return out;
}

bool solve_damped(const NormalEquations& eq, double lambda, bool rotation_only, Vector6d& xi) {
  xi.setZero();
  if (rotation_only) {
    Eigen::Matrix3d A = eq.H.block<3, 3>(3, 3);
    A.diagonal() *= 1.0 + lambda;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0).all()) return false;
    xi.tail<3>() = ldlt.solve(-eq.g.tail<3>());
  } else {
    Eigen::Matrix<double, 6, 6> A = eq.H;
    A.diagonal() *= 1.0 + lambda;
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0).all()) return false;
    xi = ldlt.solve(-eq.g);
  }
  return xi.allFinite();
}

void IcpTracker::build_model_pyramid(const RaycastResult& model) {
  model_points_.resize(static_cast<std::size_t>(config_.num_levels));
  model_normals_.resize(static_cast<std::size_t>(config_.num_levels));
  for (int l = 1; l < config_.num_levels; ++l) {
    const Image<Float4>& points = l == 1 ? model.points_W : model_points_[l - 1];
    const Image<Float4>& normals = l == 1 ? model.normals_W : model_normals_[l - 1];
    // Into the previous frame's buffers (fresh megabytes every frame cost page faults).
    downsample_with_holes(points, false, model_points_[l]);
    downsample_with_holes(normals, true, model_normals_[l]);
  }
}

IcpPassSettings IcpTracker::pass_settings(int level, int levels) const {
  // s = 1 at the coarsest level, 0 at the finest: gate and kernel scale shrink towards level 0.
  const float s = levels > 1 ? static_cast<float>(level) / static_cast<float>(levels - 1) : 0.f;
  const auto lerp = [s](float fine, float coarse) { return fine + s * (coarse - fine); };
  IcpPassSettings pass;
  pass.params.dist_sq_threshold_m2 = lerp(config_.dist_sq_fine_m2, config_.dist_sq_coarse_m2);
  pass.params.min_normal_cos =
      config_.max_normal_angle_deg >= 180.f
          ? -2.f
          : std::cos(config_.max_normal_angle_deg * static_cast<float>(M_PI) / 180.f);
  pass.params.interpolate_points = config_.interpolate_points ? 1 : 0;
  pass.params.interpolate_normals = config_.interpolate_normals ? 1 : 0;
  pass.params.robust_kernel = static_cast<int>(config_.robust_kernel);
  pass.params.robust_scale_m = lerp(config_.robust_fine_m, config_.robust_coarse_m);
  pass.params.depth_weight_near_m = config_.depth_weight_near_m;
  pass.params.depth_weight_far_m = config_.depth_weight_far_m;
  pass.params.noise_ref_depth_m = config_.noise_ref_depth_m;
  pass.huber_delta_m = 0.f;  // the weights are folded into the point terms (shared/icp.h)
  pass.rotation_only = level >= levels - config_.rotation_only_levels;
  return pass;
}

IcpPassSettings IcpTracker::quality_settings(const IcpPassSettings& finest) const {
  IcpPassSettings plain = finest;
  plain.params.dist_sq_threshold_m2 = config_.quality_dist_sq_m2;
  plain.params.min_normal_cos = -2.f;
  plain.params.robust_kernel = KF_ICP_ROBUST_NONE;
  plain.params.depth_weight_far_m = plain.params.depth_weight_near_m;
  plain.params.noise_ref_depth_m = 0.f;
  plain.rotation_only = false;
  return plain;
}

IcpLevelData IcpTracker::level_data(const DepthPyramid& frame, const RaycastResult& model,
                                    int level) const {
  const PyramidLevel& in = frame.levels[level];
  IcpLevelData data;
  data.depth_m = &in.depth_m;
  data.normals_C = &in.normals_C;
  data.K = in.K;
  data.model_points_W = level == 0 ? &model.points_W : &model_points_[level];
  data.model_normals_W = level == 0 ? &model.normals_W : &model_normals_[level];
  data.K_model = level == 0 ? model.K : model.K.downsampled(1 << level);
  data.T_W_V = model.T_W_C;
  // New images for this level and frame: device backends upload once, not per iteration.
  static std::atomic<std::uint64_t> next_version{1};
  data.data_version = next_version++;
  return data;
}

std::vector<PhotometricLevelData> IcpTracker::photometric_data(const DepthPyramid& frame,
                                                               const PhotometricFrames& rgb,
                                                               int level) const {
  std::vector<std::pair<const IntensityPyramid*, const IntensityPyramid*>> channels = {
      {rgb.frame, rgb.reference}};
  channels.insert(channels.end(), rgb.more_channels.begin(), rgb.more_channels.end());
  std::vector<PhotometricLevelData> out;
  for (const auto& [frame_pyramid, reference_pyramid] : channels) {
    const IntensityLevel& in = frame_pyramid->levels[level];
    const IntensityLevel& ref = reference_pyramid->levels[level];
    PhotometricLevelData data;
    data.depth_m = &frame.levels[level].depth_m;
    data.intensity = &in.selected;
    data.K = frame.levels[level].K;
    data.intensity_V = &ref.intensity;
    data.grad_x_V = &ref.grad_x;
    data.grad_y_V = &ref.grad_y;
    data.K_V = data.K;
    data.T_W_V = rgb.T_W_V;
    static std::atomic<std::uint64_t> next_version{1};
    data.data_version = next_version++;
    out.push_back(data);
  }
  return out;
}

kf_photometric_params IcpTracker::photometric_params() const {
  return {config_.rgb_max_abs_residual, config_.rgb_min_gradient * config_.rgb_min_gradient,
          config_.rgb_huber};
}

long IcpTracker::solve_level(const IcpLevelData& data,
                             const std::vector<PhotometricLevelData>* photometric,
                             const IcpPassSettings& pass, int iterations, Pose& T_good,
                             int& iterations_done, NormalEquations& rgb_good) {
  // How the level starts and ends: ICP's settings, or the joint solve's (rgb_lm_initial_lambda,
  // rgb_termination; an end of 0 is ICP's).
  const bool joint = photometric != nullptr;
  double lambda = joint ? config_.rgb_lm_initial_lambda : config_.lm_initial_lambda;
  const bool take_last_step = joint && config_.rgb_termination > 0;
  const double end_step = take_last_step ? config_.rgb_termination : config_.termination;
  double f_good = 1e30;
  long count_good = 0;
  NormalEquations eq_good;
  Pose T = T_good;
  const kf_photometric_params rgb_params = photometric_params();
  for (int it = 0; it < iterations; ++it) {
    ++iterations_done;
    NormalEquations eq = backend_.compute(data, T, pass);
    if (eq.count < 6) break;
    NormalEquations rgb;
    if (photometric != nullptr) {
      // The channels' terms pooled: their sums add, and the mean is over all of them.
      rgb = backend_.compute_photometric(photometric->front(), T, rgb_params);
      for (std::size_t c = 1; c < photometric->size(); ++c)
        rgb += backend_.compute_photometric((*photometric)[c], T, rgb_params);
      eq = joint_equations(eq, rgb, config_.rgb_weight);
    }
    // InfiniTAM's cost, the mean residual over the matches; a step that loses a tenth of the
    // matches counts as worse too, or a wild rotation at a coarse level could "improve" the
    // mean by pushing points out of the gate. (The joint system holds means already.)
    const double f = photometric != nullptr
                         ? eq.weighted_sq_residual
                         : eq.weighted_sq_residual / static_cast<double>(eq.count);
    if (f > f_good || eq.count < count_good * 9 / 10) {
      // The last step raised the error: back to the good pose, damp more.
      lambda = std::max(lambda * 10.0, 1e-4);
    } else {
      T_good = T;
      f_good = f;
      count_good = eq.count;
      eq_good = eq;
      rgb_good = rgb;
      lambda /= 10.0;
    }
    Vector6d xi;
    if (!solve_damped(eq_good, lambda, pass.rotation_only, xi)) break;
    limit_step(xi, config_.iteration_max_translation_m,
               config_.iteration_max_rotation_deg * M_PI / 180.0);
    T = orthonormalized(T_good * se3_exp(xi));  // camera-frame update (shared/icp.h)
    if (xi.norm() < end_step) {
      // Taken unchecked (InfiniTAM's end: a step this short does not raise the cost), or
      // dropped (ICP's end).
      if (take_last_step) T_good = T;
      break;
    }
  }
  return count_good;
}

TrackingResult IcpTracker::track(const DepthPyramid& frame, const RaycastResult& model,
                                 const Pose& T_init, const PhotometricFrames* rgb) {
  TrackingResult result;
  result.T_W_C = T_init;
  if (!is_valid_pose(T_init, 1e-4) || !is_valid_pose(model.T_W_C, 1e-4)) {
    result.failure = "initial estimate or model view is not a valid pose";
    return result;
  }
  build_model_pyramid(model);
  const int levels = std::min<int>(config_.num_levels, static_cast<int>(frame.levels.size()));
  const auto usable = [levels](const IntensityPyramid* p) {
    return p != nullptr && static_cast<int>(p->levels.size()) >= levels;
  };
  bool with_rgb =
      config_.use_color && rgb != nullptr && usable(rgb->frame) && usable(rgb->reference);
  if (with_rgb)
    for (const auto& [frame_pyramid, reference_pyramid] : rgb->more_channels)
      with_rgb = with_rgb && usable(frame_pyramid) && usable(reference_pyramid);
  IcpLevelData finest;
  // The photometric system at the estimate, on the finest level that has one.
  NormalEquations rgb_finest;
  for (int level = levels - 1; level >= 0; --level) {
    const int iterations =
        config_.iterations[std::min<std::size_t>(level, config_.iterations.size() - 1)];
    const IcpLevelData data = level_data(frame, model, level);
    const bool rgb_here =
        with_rgb && level < config_.rgb_levels && level >= config_.rgb_first_level;
    std::vector<PhotometricLevelData> rgb_data;
    if (rgb_here) rgb_data = photometric_data(frame, *rgb, level);
    NormalEquations rgb_good;
    result.solve_matches =
        solve_level(data, rgb_here ? &rgb_data : nullptr, pass_settings(level, levels), iterations,
                    result.T_W_C, result.iterations, rgb_good);
    if (rgb_here) rgb_finest = rgb_good;
    if (level == 0) finest = data;
  }
  result.photometric_terms = rgb_finest.count;
  // The quality pass reuses the finest level's images (same data_version: no new upload).
  const NormalEquations quality =
      backend_.compute(finest, result.T_W_C, quality_settings(pass_settings(0, levels)));
  long valid = 0;
  for (float d : frame.levels[0].depth_m.pixels()) valid += d > 0;
  if (result.photometric_terms > 0) {
    const NormalEquations joint = joint_equations(quality, rgb_finest, config_.rgb_weight);
    check_quality(quality, &joint, valid, T_init, result);
  } else {
    check_quality(quality, nullptr, valid, T_init, result);
  }
  return result;
}

namespace {
// Smallest over largest eigenvalue (0 when the largest is not positive).
double eigenvalue_ratio(const Eigen::Matrix<double, 6, 6>& H) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  return hi > 0 ? lo / hi : 0.0;
}
}  // namespace

void IcpTracker::check_quality(const NormalEquations& eq, const NormalEquations* joint,
                               long valid_pixels, const Pose& T_init,
                               TrackingResult& result) const {
  result.inlier_ratio = valid_pixels > 0 ? static_cast<double>(eq.count) / valid_pixels : 0.0;
  result.residual_rms_m = eq.count > 0 ? std::sqrt(eq.sq_residual / eq.count) : 0.0;
  result.icp_condition = eigenvalue_ratio(eq.H);
  result.depth_degenerate = result.icp_condition < config_.degenerate_condition;
  result.condition = joint != nullptr ? eigenvalue_ratio(joint->H) : result.icp_condition;
  const Pose step = T_init.inverse() * result.T_W_C;
  const double step_deg = rotation_angle_rad(step) * 180.0 / M_PI;
  result.ok = false;
  if (!is_valid_pose(result.T_W_C, 1e-4)) {
    result.failure = "estimate is not a valid pose";
  } else if (result.inlier_ratio < config_.min_inlier_ratio) {
    result.failure =
        fmt::format("inlier ratio {:.3f} < {:.3f}", result.inlier_ratio, config_.min_inlier_ratio);
  } else if (static_cast<double>(result.solve_matches) <
             config_.min_inlier_ratio * static_cast<double>(valid_pixels)) {
    // The weights (depth, robust kernel) left too little to solve with: the estimate was not
    // refined at the finest level, however well the frame happens to agree with the map.
    result.failure =
        fmt::format("only {} matches of nonzero weight in the finest solve", result.solve_matches);
  } else if (result.residual_rms_m > config_.max_residual_rms_m) {
    result.failure = fmt::format("residual rms {:.4f} m > {:.4f} m", result.residual_rms_m,
                                 config_.max_residual_rms_m);
  } else if (!(result.condition >= config_.min_condition)) {
    result.failure =
        fmt::format("ill-conditioned system (eigenvalue ratio {:.2e})", result.condition);
  } else if (step.translation().norm() > config_.frame_max_translation_m) {
    result.failure = fmt::format("translation jump {:.3f} m", step.translation().norm());
  } else if (step_deg > config_.frame_max_rotation_deg) {
    result.failure = fmt::format("rotation jump {:.1f} deg", step_deg);
  } else {
    result.ok = true;
  }
}

}  // namespace kf
