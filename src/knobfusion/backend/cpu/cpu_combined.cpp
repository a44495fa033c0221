// The Combined kernel on the CPU (the oracle of the OpenCL one): Depth Fusion that keeps, per
// pixel, the key of the voxel with the smallest |sdf| (shared/combined.h; the fusion loop is
// cpu_fusion.cpp's), then resolves the keys to points and splats them over their footprints
// (or, with radius 0, fills one-pixel holes as the paper did).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdlib>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/shared/combined.h"

namespace kf {

namespace {

// The paper's post-pass: one-pixel holes from their 3x3 neighbourhood (kf_combined_fill_hole).
void fill_one_pixel_holes(const Image<Float4>& resolved, Image<Float4>& out) {
  static_assert(sizeof(Float4) == sizeof(kf_float4));
  const kf_float4* points = reinterpret_cast<const kf_float4*>(resolved.data());
  const int width = resolved.width(), height = resolved.height();
  out = resolved;
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y)
      for (int x = 0; x < width; ++x) {
        kf_float3 f;
        if (kf_combined_fill_hole(points, width, height, x, y, &f))
          out.at(x, y) = Float4{f.x, f.y, f.z, 1.f};
      }
  });
}

}  // namespace

// kf_combined_splat_depth for every pixel: shared/combined.h's row form (the same bits, which
// the compiler vectorises), rows in parallel.
void cpu_splat_depths(const Image<float>& z_map, float fx, float voxel_m, float mu_m, int radius,
                      Image<float>& out) {
  Image<float> r_map;
  cpu_splat_depths(z_map, fx, voxel_m, mu_m, radius, out, r_map);
}

void cpu_splat_depths(const Image<float>& z_map, float fx, float voxel_m, float mu_m, int radius,
                      Image<float>& out, Image<float>& r_map) {
  const int width = z_map.width(), height = z_map.height();
  r_map.resize(width, height, 0.f);
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const float z = z_map.at(x, y);
        r_map.at(x, y) = z > 0.f ? kf_combined_splat_radius(z, fx, voxel_m, radius) : 0.f;
      }
  });
  out.resize(width, height, 0.f);
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
    thread_local std::vector<float> front, sum_w;  // scratch rows, kept between frames
    front.resize(width);
    sum_w.resize(width);
    for (int y = r.begin(); y < r.end(); ++y)
      kf_combined_splat_row(z_map.data(), r_map.data(), width, height, y, mu_m, radius,
                            front.data(), &out.at(0, y), sum_w.data());
  });
}

namespace {

// Footprint splatting (kf_combined_splat_depth): every pixel's point from the splatted depth.
void splat_points(const Image<Float4>& resolved, const MapFrame& frame, const kf_map_params& params,
                  int radius, CpuCombinedScratch& scratch, Image<Float4>& out) {
  const int width = resolved.width(), height = resolved.height();
  const kf_pose T_C_W = to_kf_pose(frame.T_W_C.inverse()), T_W_C = to_kf_pose(frame.T_W_C);
  const kf_intrinsics K = to_kf_intrinsics(frame.K);
  Image<float>& z_map = scratch.z_map;
  Image<float>& splatted = scratch.splatted;
  z_map.resize(width, height, 0.f);
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 16), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const Float4& p = resolved.at(x, y);
        z_map.at(x, y) = kf_combined_camera_depth(p.x, p.y, p.z, p.w, T_C_W);
      }
  });
  cpu_splat_depths(z_map, K.fx, params.voxel_size_m, params.mu_m, radius, splatted, scratch.r_map);
  out.resize(width, height, Float4{});
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y)
      for (int x = 0; x < width; ++x) {
        const float z = splatted.at(x, y);
        if (!(z > 0.f)) {
          out.at(x, y) = Float4{};
          continue;
        }
        const kf_float3 p = kf_pose_apply(T_W_C, kf_backproject(K, (float)x, (float)y, z));
        out.at(x, y) = Float4{p.x, p.y, p.z, 1.f};
      }
  });
}

}  // namespace

void cpu_fuse_and_project(TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame,
                          CpuCombinedScratch& scratch, RaycastResult& out) {
  const PinholeIntrinsics& K = frame.K;
  cpu_integrate_blocks_with_keys(map, slots, frame, scratch.thread_keys, scratch.keys);
  const std::vector<std::uint64_t>& keys = scratch.keys;

  const kf_pose T_C_W = to_kf_pose(frame.T_W_C.inverse()), T_W_C = to_kf_pose(frame.T_W_C);
  const kf_map_params params = map.params();
  Image<Float4>& resolved = scratch.resolved;
  resolved.resize(K.width, K.height, Float4{});
  tbb::parallel_for(
      tbb::blocked_range<int>(0, K.height, 8), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y)
          for (int x = 0; x < K.width; ++x) {
            kf_float3 p;
            if (kf_combined_resolve(keys[static_cast<std::size_t>(y) * K.width + x], map.entries(),
                                    map.voxels(), params, T_C_W, T_W_C, &p))
              resolved.at(x, y) = Float4{p.x, p.y, p.z, 1.f};
          }
      });
  out.K = K;
  out.T_W_C = frame.T_W_C;
  const int splat_radius = map.config().combined_splat_radius_px;
  if (splat_radius > 0) {
    splat_points(resolved, frame, params, splat_radius, scratch, out.points_W);
  } else {
    fill_one_pixel_holes(resolved, out.points_W);
  }
}

}  // namespace kf
