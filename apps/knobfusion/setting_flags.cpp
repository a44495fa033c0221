#include "setting_flags.hpp"

#include "knobfusion/pipeline/config_json.hpp"

namespace kf::cli {

template <class T>
void SettingFlags::add(CLI::Option_group* group, const std::string& flag, const std::string& help,
                       T initial, std::function<void(PipelineConfig&, const T&)> apply) {
  auto value = std::make_shared<T>(initial);
  storage_.push_back(value);
  CLI::Option* option = group->add_option(flag, *value, help)->default_val(initial);
  bindings_.push_back({option, [value, apply](PipelineConfig& c) { apply(c, *value); }});
}

void SettingFlags::add_switch(CLI::Option_group* group, const std::string& flag,
                              const std::string& help, std::function<void(PipelineConfig&)> apply) {
  CLI::Option* option = group->add_flag(flag, help);
  bindings_.push_back({option, std::move(apply)});
}

void SettingFlags::add_to(CLI::App* app) {
  const PipelineConfig d;
  app->add_option("--config", config_file,
                  "JSON file of settings (keys as in the report's \"settings\"); flags given on "
                  "the command line "
                  "override it")
      ->check(CLI::ExistingFile);

  // Backends: --backend first, so that --map-backend / --icp-backend override it.
  auto* backends =
      app->add_option_group("Backends", "which backend runs each stage; OpenCL designs");
  add<std::string>(
      backends, "--backend", "backend of every stage: cpu or opencl", d.backend.map,
      [](PipelineConfig& c, const std::string& v) { c.backend.map = c.backend.icp = v; });
  bindings_.back().option->check(CLI::IsMember({"cpu", "opencl"}));
  add<std::string>(backends, "--map-backend",
                   "backend of fusion and ray casting (overrides --backend)", d.backend.map,
                   [](PipelineConfig& c, const std::string& v) { c.backend.map = v; });
  bindings_.back().option->check(CLI::IsMember({"cpu", "opencl"}));
  add<std::string>(backends, "--icp-backend", "backend of ICP (overrides --backend)", d.backend.icp,
                   [](PipelineConfig& c, const std::string& v) { c.backend.icp = v; });
  bindings_.back().option->check(CLI::IsMember({"cpu", "opencl"}));
  add<std::string>(
      backends, "--device",
      "OpenCL device: index 'P:D' or part of its name (default: first GPU, else first device)",
      d.backend.device, [](PipelineConfig& c, const std::string& v) { c.backend.device = v; });
  add<std::string>(backends, "--preset",
                   "OpenCL knob preset: default, cpu-fast, gpu, paper-de1-best, fpga-de1-like "
                   "(`knobfusion knobs presets`; default: the device type's, cpu-fast or gpu)",
                   d.backend.preset,
                   [](PipelineConfig& c, const std::string& v) { c.backend.preset = v; });
  add<std::string>(backends, "--knobs-fusion",
                   "Depth Fusion knob set onto the preset's, e.g. 'xyz_loop=wi,cache_voxels=1'",
                   d.backend.knobs.fusion,
                   [](PipelineConfig& c, const std::string& v) { c.backend.knobs.fusion = v; });
  add<std::string>(backends, "--knobs-raycast", "Ray Casting knob set", d.backend.knobs.raycast,
                   [](PipelineConfig& c, const std::string& v) { c.backend.knobs.raycast = v; });
  add<std::string>(backends, "--knobs-combined", "Combined kernel knob set",
                   d.backend.knobs.combined,
                   [](PipelineConfig& c, const std::string& v) { c.backend.knobs.combined = v; });
  add<std::string>(backends, "--knobs-icp", "ICP knob set", d.backend.knobs.icp,
                   [](PipelineConfig& c, const std::string& v) { c.backend.knobs.icp = v; });
  add_switch(backends, "--combined",
             "fuse and ray cast with the paper's Combined kernel (Algorithm 1)",
             [](PipelineConfig& c) { c.backend.combined = true; });

  auto* map = app->add_option_group("Map", "the TSDF map (paper defaults)");
  add<float>(map, "--voxel-size", "voxel edge in metres", d.map.voxel_size_m,
             [](PipelineConfig& c, const float& v) { c.map.voxel_size_m = v; });
  add<float>(map, "--mu", "truncation distance in metres", d.map.mu_m,
             [](PipelineConfig& c, const float& v) { c.map.mu_m = v; });
  add<int>(map, "--max-weight", "TSDF weight cap", d.map.max_weight,
           [](PipelineConfig& c, const int& v) { c.map.max_weight = v; });
  add<int>(map, "--buckets", "hash buckets (a power of two)", d.map.num_buckets,
           [](PipelineConfig& c, const int& v) { c.map.num_buckets = v; });
  add<int>(map, "--excess", "hash excess-list entries", d.map.excess_size,
           [](PipelineConfig& c, const int& v) { c.map.excess_size = v; });
  add<int>(map, "--blocks", "voxel-block pool size (blocks of 8x8x8 voxels)", d.map.num_blocks,
           [](PipelineConfig& c, const int& v) { c.map.num_blocks = v; });
  add<int>(map, "--combined-splat",
           "Combined kernel post-pass: splat each selected voxel over up to this many pixels "
           "(0 = the paper's one-pixel hole fill)",
           d.map.combined_splat_radius_px,
           [](PipelineConfig& c, const int& v) { c.map.combined_splat_radius_px = v; });

  auto* pre = app->add_option_group("Depth", "depth preprocessing");
  add<float>(pre, "--min-depth", "readings nearer than this (m) are ignored",
             d.preprocess.min_depth_m,
             [](PipelineConfig& c, const float& v) { c.preprocess.min_depth_m = v; });
  add<float>(pre, "--max-depth", "readings further than this (m) are ignored",
             d.preprocess.max_depth_m,
             [](PipelineConfig& c, const float& v) { c.preprocess.max_depth_m = v; });
  add_switch(pre, "--bilateral", "bilateral-filter the depth (KinectFusion eq. 2)",
             [](PipelineConfig& c) { c.preprocess.bilateral = true; });

  auto* icp = app->add_option_group("Tracking", "ICP tracking");
  add<std::string>(icp, "--poses", "track (ICP) or gt (fuse with the ground-truth poses)", "track",
                   [](PipelineConfig& c, const std::string& v) {
                     c.pose_source = v == "gt" ? PoseSource::kGroundTruth : PoseSource::kTracking;
                   });
  bindings_.back().option->check(CLI::IsMember({"track", "gt"}));
  add_switch(icp, "--start-at-gt",
             "take the first pose from the ground truth instead of the identity",
             [](PipelineConfig& c) { c.start_at_ground_truth = true; });
  add<int>(icp, "--icp-levels", "pyramid levels", d.icp.num_levels,
           [](PipelineConfig& c, const int& v) { c.icp.num_levels = v; });
  add<int>(icp, "--icp-rotation-levels", "coarsest levels that solve rotation only",
           d.icp.rotation_only_levels,
           [](PipelineConfig& c, const int& v) { c.icp.rotation_only_levels = v; });
  add<std::vector<int>>(icp, "--icp-iterations", "iterations per level, finest first",
                        d.icp.iterations,
                        [](PipelineConfig& c, const std::vector<int>& v) { c.icp.iterations = v; });
  add<float>(icp, "--icp-dist-coarse", "squared distance gate at the coarsest level (m^2)",
             d.icp.dist_sq_coarse_m2,
             [](PipelineConfig& c, const float& v) { c.icp.dist_sq_coarse_m2 = v; });
  add<float>(icp, "--icp-dist-fine", "squared distance gate at the finest level (m^2)",
             d.icp.dist_sq_fine_m2,
             [](PipelineConfig& c, const float& v) { c.icp.dist_sq_fine_m2 = v; });
  add<float>(icp, "--icp-normal-angle", "normal-compatibility gate in degrees (180 = off)",
             d.icp.max_normal_angle_deg,
             [](PipelineConfig& c, const float& v) { c.icp.max_normal_angle_deg = v; });
  add<std::string>(icp, "--icp-robust", "robust kernel of the residuals: none, huber or tukey",
                   robust_kernel_name(d.icp.robust_kernel),
                   [](PipelineConfig& c, const std::string& v) {
                     c.icp.robust_kernel = parse_robust_kernel(v);
                   });
  bindings_.back().option->check(CLI::IsMember({"none", "huber", "tukey"}));
  add<float>(icp, "--icp-robust-coarse", "robust kernel scale at the coarsest level (m)",
             d.icp.robust_coarse_m,
             [](PipelineConfig& c, const float& v) { c.icp.robust_coarse_m = v; });
  add<float>(icp, "--icp-robust-fine", "robust kernel scale at the finest level (m)",
             d.icp.robust_fine_m,
             [](PipelineConfig& c, const float& v) { c.icp.robust_fine_m = v; });
  add<float>(icp, "--icp-depth-weight-near", "depth weight: full weight at this depth (m)",
             d.icp.depth_weight_near_m,
             [](PipelineConfig& c, const float& v) { c.icp.depth_weight_near_m = v; });
  add<float>(icp, "--icp-depth-weight-far",
             "depth weight: zero weight at this depth (m; <= near: no depth weighting)",
             d.icp.depth_weight_far_m,
             [](PipelineConfig& c, const float& v) { c.icp.depth_weight_far_m = v; });
  add<float>(icp, "--icp-noise-weight",
             "weight by the inverse variance of Kinect depth noise, 1 up to this depth (m; 0 = "
             "off)",
             d.icp.noise_ref_depth_m,
             [](PipelineConfig& c, const float& v) { c.icp.noise_ref_depth_m = v; });
  add<double>(icp, "--icp-termination", "a level ends when its step |xi| falls below this",
              d.icp.termination, [](PipelineConfig& c, const double& v) { c.icp.termination = v; });
  add<double>(icp, "--icp-lm-lambda", "Levenberg-Marquardt damping at the start of a level",
              d.icp.lm_initial_lambda,
              [](PipelineConfig& c, const double& v) { c.icp.lm_initial_lambda = v; });
  add<double>(icp, "--icp-iteration-max-translation",
              "trust region: one iteration moves the pose at most this far (m)",
              d.icp.iteration_max_translation_m,
              [](PipelineConfig& c, const double& v) { c.icp.iteration_max_translation_m = v; });
  add<double>(icp, "--icp-iteration-max-rotation",
              "trust region: one iteration turns the pose at most this far (degrees)",
              d.icp.iteration_max_rotation_deg,
              [](PipelineConfig& c, const double& v) { c.icp.iteration_max_rotation_deg = v; });
  add<double>(icp, "--motion-prior",
              "start ICP at the last pose moved on by this fraction of the last frame-to-frame "
              "motion (0 = last pose, 1 = constant velocity)",
              d.motion_prior, [](PipelineConfig& c, const double& v) { c.motion_prior = v; });
  add_switch(icp, "--icp-nearest-points", "nearest (not bilinear) lookup of the model points",
             [](PipelineConfig& c) { c.icp.interpolate_points = false; });
  add_switch(icp, "--icp-nearest-normals", "nearest (not bilinear) lookup of the model normals",
             [](PipelineConfig& c) { c.icp.interpolate_normals = false; });
  add<float>(icp, "--quality-dist",
             "squared distance gate (m^2) of the tracking-quality check's matches",
             d.icp.quality_dist_sq_m2,
             [](PipelineConfig& c, const float& v) { c.icp.quality_dist_sq_m2 = v; });
  add<double>(icp, "--min-inlier-ratio", "tracking fails below this fraction of matched pixels",
              d.icp.min_inlier_ratio,
              [](PipelineConfig& c, const double& v) { c.icp.min_inlier_ratio = v; });
  add<double>(icp, "--max-residual", "tracking fails above this residual rms (m)",
              d.icp.max_residual_rms_m,
              [](PipelineConfig& c, const double& v) { c.icp.max_residual_rms_m = v; });
  add<double>(icp, "--max-frame-translation",
              "tracking fails when the estimate moved further than this from its start (m)",
              d.icp.frame_max_translation_m,
              [](PipelineConfig& c, const double& v) { c.icp.frame_max_translation_m = v; });
  add<double>(icp, "--max-frame-rotation",
              "tracking fails when the estimate turned further than this from its start (degrees)",
              d.icp.frame_max_rotation_deg,
              [](PipelineConfig& c, const double& v) { c.icp.frame_max_rotation_deg = v; });
  add<double>(icp, "--min-condition",
              "tracking fails when the 6x6 system's smallest / largest eigenvalue is below this",
              d.icp.min_condition,
              [](PipelineConfig& c, const double& v) { c.icp.min_condition = v; });

  add<std::string>(icp, "--track",
                   "depth (point-to-plane ICP) or rgbd (ICP plus a photometric term, "
                   "--rgb-reference; needs colour)",
                   d.icp.use_color ? "rgbd" : "depth",
                   [](PipelineConfig& c, const std::string& v) { c.icp.use_color = v == "rgbd"; });
  bindings_.back().option->check(CLI::IsMember({"depth", "rgbd"}));
  add<std::string>(icp, "--rgb-reference",
                   "rgbd: compare each frame with the previous frame or with the model's colour "
                   "(model: needs --color)",
                   rgb_reference_name(d.icp.rgb_reference),
                   [](PipelineConfig& c, const std::string& v) {
                     c.icp.rgb_reference = parse_rgb_reference(v);
                   });
  bindings_.back().option->check(CLI::IsMember({"frame", "model"}));
  add<double>(icp, "--rgb-weight",
              "rgbd: weight of the mean squared intensity residual against ICP's (m^2)",
              d.icp.rgb_weight, [](PipelineConfig& c, const double& v) { c.icp.rgb_weight = v; });
  add<int>(icp, "--rgb-levels", "rgbd: the finest pyramid levels that use the photometric term",
           d.icp.rgb_levels, [](PipelineConfig& c, const int& v) { c.icp.rgb_levels = v; });
  add<int>(icp, "--rgb-first-level",
           "rgbd: the finest pyramid level that uses the photometric term (0: full resolution)",
           d.icp.rgb_first_level,
           [](PipelineConfig& c, const int& v) { c.icp.rgb_first_level = v; });
  add<double>(icp, "--rgb-lm-lambda",
              "rgbd: Levenberg-Marquardt damping at the start of a level with the photometric term",
              d.icp.rgb_lm_initial_lambda,
              [](PipelineConfig& c, const double& v) { c.icp.rgb_lm_initial_lambda = v; });
  add<double>(icp, "--rgb-termination",
              "rgbd: a level with the photometric term ends once a step is shorter than this, "
              "taking it (0: ICP's end, --icp-termination)",
              d.icp.rgb_termination,
              [](PipelineConfig& c, const double& v) { c.icp.rgb_termination = v; });
  add<float>(icp, "--rgb-max-residual",
             "rgbd: an intensity difference (in [0, 1]) beyond this is an outlier",
             d.icp.rgb_max_abs_residual,
             [](PipelineConfig& c, const float& v) { c.icp.rgb_max_abs_residual = v; });
  add<float>(icp, "--rgb-huber",
             "rgbd: Huber scale of the intensity residual (robust weights; 0: off)",
             d.icp.rgb_huber, [](PipelineConfig& c, const float& v) { c.icp.rgb_huber = v; });
  add<float>(icp, "--rgb-min-gradient",
             "rgbd: pixels of the reference with a flatter intensity (per pixel) carry no term",
             d.icp.rgb_min_gradient,
             [](PipelineConfig& c, const float& v) { c.icp.rgb_min_gradient = v; });
  add<int>(icp, "--rgb-channels",
           "rgbd: 1 compares luma, 3 red, green and blue, each channel a term of its own",
           d.icp.rgb_channels, [](PipelineConfig& c, const int& v) { c.icp.rgb_channels = v; });
  bindings_.back().option->check(CLI::IsMember({1, 3}));
  add_switch(icp, "--rgb-raw-exposure",
             "rgbd: compare raw intensities (no per-frame exposure normalization)",
             [](PipelineConfig& c) { c.icp.rgb_normalize_exposure = false; });
  add<double>(icp, "--degenerate-condition",
              "frames.csv marks the depth-only system degenerate below this eigenvalue ratio",
              d.icp.degenerate_condition,
              [](PipelineConfig& c, const double& v) { c.icp.degenerate_condition = v; });

  auto* cast = app->add_option_group("Ray casting", "the model view ICP tracks against");
  add_switch(cast, "--no-interpolate", "nearest-voxel reads (the paper's Interpolate = 0)",
             [](PipelineConfig& c) { c.raycast.interpolate = false; });
  add_switch(cast, "--no-refine", "no re-read correction after the crossing (Refine = 0)",
             [](PipelineConfig& c) { c.raycast.refine = false; });
  add<int>(cast, "--minmax",
           "0 march to max depth, 1 end from the range image, 2 start and end from it",
           d.raycast.minmax, [](PipelineConfig& c, const int& v) { c.raycast.minmax = v; });
  bindings_.back().option->check(CLI::Range(0, 2));
  add_switch(cast, "--color", "fuse colour (when the input has it) and colour the mesh",
             [](PipelineConfig& c) {
               c.fuse_color = true;
               c.map.with_color = true;
             });
  add_switch(cast, "--no-color-time-align",
             "use each colour image as captured, not resampled at its depth's instant",
             [](PipelineConfig& c) { c.align_color_time = false; });
}

PipelineConfig SettingFlags::resolve() const {
  PipelineConfig config;
  if (!config_file.empty()) apply_json_file(config, config_file);
  for (const Binding& b : bindings_)
    if (b.option->count() > 0) b.apply(config);
  validate(config);
  return config;
}

}  // namespace kf::cli
