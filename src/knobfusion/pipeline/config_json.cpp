#include "knobfusion/pipeline/config_json.hpp"

#include <fmt/format.h>

#include <fstream>

#include "knobfusion/core/error.hpp"

namespace kf {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MapConfig, voxel_size_m, mu_m, max_weight,
                                                num_buckets, excess_size, num_blocks, with_color,
                                                combined_splat_radius_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PreprocessConfig, min_depth_m, max_depth_m,
                                                bilateral, bilateral_sigma_px, bilateral_sigma_m)
// The kernel's names are robust_kernel_name's.
void to_json(nlohmann::json& j, const RobustKernel& k) {
  j = robust_kernel_name(k);
}
void from_json(const nlohmann::json& j, RobustKernel& k) {
  k = parse_robust_kernel(j.get<std::string>());
}
// The reference's names are rgb_reference_name's.
void to_json(nlohmann::json& j, const RgbReference& r) {
  j = rgb_reference_name(r);
}
void from_json(const nlohmann::json& j, RgbReference& r) {
  r = parse_rgb_reference(j.get<std::string>());
}
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(
    IcpTrackerConfig, num_levels, rotation_only_levels, iterations, dist_sq_coarse_m2,
    dist_sq_fine_m2, max_normal_angle_deg, interpolate_points, interpolate_normals, robust_kernel,
    robust_coarse_m, robust_fine_m, depth_weight_near_m, depth_weight_far_m, noise_ref_depth_m,
    termination, lm_initial_lambda, iteration_max_translation_m, iteration_max_rotation_deg,
    quality_dist_sq_m2, min_inlier_ratio, max_residual_rms_m, min_condition,
    frame_max_translation_m, frame_max_rotation_deg, degenerate_condition, use_color, rgb_reference,
    rgb_weight, rgb_levels, rgb_first_level, rgb_lm_initial_lambda, rgb_termination,
    rgb_max_abs_residual, rgb_huber, rgb_min_gradient, rgb_normalize_exposure, rgb_channels)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RaycastSettings, interpolate, refine, minmax,
                                                max_depth_m)
NLOHMANN_JSON_SERIALIZE_ENUM(PoseSource, {{PoseSource::kTracking, "tracking"},
                                          {PoseSource::kGroundTruth, "gt"}})
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(BackendKnobs, fusion, raycast, combined, icp)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(BackendConfig, map, icp, device, preset, knobs,
                                                combined)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PipelineConfig, map, preprocess, icp, raycast,
                                                pose_source, start_at_ground_truth, fuse_color,
                                                backend, min_valid_fraction, motion_prior,
                                                align_color_time)

namespace {

// What a setting's value must be, by the type of its default.
const char* kind_of(const nlohmann::json& v) {
  if (v.is_boolean()) return "true or false";
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "a list";
  return "an object";
}

bool same_kind(const nlohmann::json& given, const nlohmann::json& known) {
  if (known.is_number_integer()) return given.is_number_integer();
  if (known.is_number()) return given.is_number();
  if (known.is_array()) {
    if (!given.is_array()) return false;
    for (const nlohmann::json& e : given)
      if (!known.empty() && !same_kind(e, known.front())) return false;
    return true;
  }
  return std::string(kind_of(given)) == kind_of(known);
}

// Every key of `given` must exist in `known` (recursively for objects), its value of the kind
// of the default's, so that a refusal names the setting.
void check_keys(const nlohmann::json& given, const nlohmann::json& known, const std::string& path,
                const std::string& source) {
  if (!given.is_object()) return;
  if (!known.is_object()) throw Error(fmt::format("{}: '{}' must not be an object", source, path));
  for (const auto& [key, value] : given.items()) {
    const std::string sub = path.empty() ? key : path + "." + key;
    if (!known.contains(key)) throw Error(fmt::format("{}: unknown setting '{}'", source, sub));
    const nlohmann::json& default_value = known.at(key);
    if (value.is_object()) {
      check_keys(value, default_value, sub, source);
    } else if (!same_kind(value, default_value)) {
      throw Error(fmt::format("{}: setting '{}' must be {}, not {}", source, sub,
                              kind_of(default_value), value.dump()));
    }
  }
}

}  // namespace

nlohmann::json to_json_value(const PipelineConfig& config) {
  return config;
}

void apply_json(PipelineConfig& config, const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(fmt::format("{}: settings must be a JSON object", source));
  const nlohmann::json current = config;
  check_keys(j, current, "", source);
  nlohmann::json merged = current;
  merged.merge_patch(j);
  // Every refusal names the file: JSON type errors, values our parsers refuse (a robust
  // kernel's name), settings out of range.
  try {
    config = merged.get<PipelineConfig>();
    validate(config);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: {}", source, e.what()));
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", source, e.what()));
  }
}

void apply_json_file(PipelineConfig& config, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open config file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, fmt::format("not valid JSON ({})", e.what()));
  }
  apply_json(config, j, path);
}

void validate(const PipelineConfig& config) {
  config.map.validate();
  validate(config.icp);
  validate(config.backend);
  if (config.icp.use_color && config.icp.rgb_reference == RgbReference::kModel &&
      !(config.fuse_color && config.map.with_color))
    throw Error(
        "icp.rgb_reference = model compares each frame with the map's colour, but the map does "
        "not fuse colour: add --color (fuse_color and map.with_color)");
}

}  // namespace kf
