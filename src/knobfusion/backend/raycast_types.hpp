#pragma once
// What ray casting produces: per pixel of the view, the surface point and normal in the world
// frame (InfiniTAM's pointsRay / normals maps), w = 1 where a surface was found, else 0.
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"

namespace kf {

struct Float4 {
  float x = 0, y = 0, z = 0, w = 0;
};
static_assert(sizeof(Float4) == 16, "Float4 must match OpenCL float4");

struct RaycastResult {
  Image<Float4> points_W;
  Image<Float4> normals_W;
  // The model's colour at points_W (MapBackend::sample_model_colors): r, g, b in 0-255, w = 1
  // where the map holds colour there, else 0. Empty until sampled.
  Image<Float4> colors;
  PinholeIntrinsics K;
  Pose T_W_C = Pose::Identity();  // the view the maps were cast from
};

// The algorithmic ray-casting knobs every backend honours (the paper's Interpolate, Refine,
// Minmax). Minmax 0: march from the camera to max_depth_m; 1: end from the range image;
// 2: start and end from it.
struct RaycastSettings {
  bool interpolate = true;
  bool refine = true;
  int minmax = 2;
  float max_depth_m = 5.0f;
};

}  // namespace kf
