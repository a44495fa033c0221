// The --config JSON: every setting by its report name, unknown keys and bad values refused with
// the file and the setting named.
#include <gtest/gtest.h>

#include <string>

#include "knobfusion/core/error.hpp"
#include "knobfusion/pipeline/config_json.hpp"

namespace kf {
namespace {

std::string error_of(const nlohmann::json& j) {
  PipelineConfig config;
  try {
    apply_json(config, j, "my.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigJson, RoundTripsEverySetting) {
  PipelineConfig config;
  config.icp.robust_kernel = RobustKernel::kTukey;
  config.icp.iteration_max_rotation_deg = 4.5;
  config.icp.frame_max_translation_m = 0.2;
  config.icp.rgb_reference = RgbReference::kModel;
  config.backend.map = "opencl";
  config.backend.preset = "gpu";
  config.backend.knobs.fusion = "xyz_loop=wi";
  config.backend.combined = true;
  const nlohmann::json j = to_json_value(config);
  EXPECT_EQ(j["icp"]["robust_kernel"], "tukey");
  EXPECT_EQ(j["icp"]["rgb_reference"], "model");
  EXPECT_EQ(j["backend"]["map"], "opencl");
  EXPECT_EQ(j["backend"]["icp"], "cpu");
  EXPECT_EQ(j["backend"]["knobs"]["fusion"], "xyz_loop=wi");
  EXPECT_EQ(j["backend"]["combined"], true);
  PipelineConfig back;
  apply_json(back, j, "round trip");
  EXPECT_EQ(to_json_value(back), j);
  EXPECT_EQ(back.icp.robust_kernel, RobustKernel::kTukey);
  EXPECT_EQ(back.icp.iteration_max_rotation_deg, 4.5);
  EXPECT_EQ(back.icp.rgb_reference, RgbReference::kModel);
}

TEST(ConfigJson, RefusesUnknownKeysAndBadValuesNamingThem) {
  const std::string unknown = error_of({{"icp", {{"max_step_rotation_rad", 0.1}}}});
  EXPECT_NE(unknown.find("my.json"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("icp.max_step_rotation_rad"), std::string::npos) << unknown;
  const std::string kernel = error_of({{"icp", {{"robust_kernel", "cauchy"}}}});
  EXPECT_NE(kernel.find("my.json"), std::string::npos) << kernel;
  EXPECT_NE(kernel.find("cauchy"), std::string::npos) << kernel;
  const std::string range = error_of({{"icp", {{"iteration_max_rotation_deg", -1.0}}}});
  EXPECT_NE(range.find("my.json"), std::string::npos) << range;
  EXPECT_NE(range.find("iteration_max_rotation_deg"), std::string::npos) << range;
  EXPECT_EQ(error_of({{"icp", {{"termination", 0.0}}}}), "");
  const std::string backend = error_of({{"backend", {{"icp", "cuda"}}}});
  EXPECT_NE(backend.find("backend.icp"), std::string::npos) << backend;
  EXPECT_NE(backend.find("cuda"), std::string::npos) << backend;
  // A value of the wrong kind names its setting and what it must be.
  EXPECT_EQ(error_of({{"map", {{"voxel_size_m", "big"}}}}),
            "my.json: setting 'map.voxel_size_m' must be a number, not \"big\"");
  EXPECT_EQ(error_of({{"map", {{"max_weight", 50.5}}}}),
            "my.json: setting 'map.max_weight' must be an integer, not 50.5");
  EXPECT_EQ(error_of({{"icp", {{"iterations", {4, "six"}}}}}),
            "my.json: setting 'icp.iterations' must be a list, not [4,\"six\"]");
  EXPECT_EQ(error_of({{"fuse_color", 1}}),
            "my.json: setting 'fuse_color' must be true or false, not 1");
  EXPECT_EQ(error_of({{"map", {{"max_weight", 50}}}, {"motion_prior", 1}}), "");  // 1 is a number
}

TEST(ConfigJson, RefusesAModelPhotometricReferenceWithoutTheMapsColour) {
  const std::string name = error_of({{"icp", {{"rgb_reference", "keyframe"}}}});
  EXPECT_NE(name.find("my.json"), std::string::npos) << name;
  EXPECT_NE(name.find("'keyframe'"), std::string::npos) << name;
  // The model's colour is the reference only where the map fuses colour.
  const std::string no_color =
      error_of({{"icp", {{"use_color", true}, {"rgb_reference", "model"}}}});
  EXPECT_NE(no_color.find("rgb_reference = model"), std::string::npos) << no_color;
  EXPECT_NE(no_color.find("--color"), std::string::npos) << no_color;
  EXPECT_EQ(error_of({{"icp", {{"use_color", true}, {"rgb_reference", "model"}}},
                      {"fuse_color", true},
                      {"map", {{"with_color", true}}}}),
            "");
  // A depth-only tracker does not read the reference.
  EXPECT_EQ(error_of({{"icp", {{"rgb_reference", "model"}}}}), "");
}

}  // namespace
}  // namespace kf
