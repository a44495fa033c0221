// The ray queue and the set-up of its rays (kf_cast_ray's first phase): the scalar form (the
// reference) and the lane form, written once with Google Highway for every SIMD target and
// chosen at run time (core/simd_target.hpp); they queue the same rays, bit for bit.
#include "knobfusion/backend/cpu/cpu_ray_batch.hpp"
#include "knobfusion/core/simd_target.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/cpu/cpu_ray_queue.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/cpu/cpu_ray_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::cpu::HWY_NAMESPACE {

// queue_rays_scalar, a vector of pixels at a time (ray_setup in every lane). Returns false,
// queueing nothing, when the rectangle is too large for the lanes' float pixel coordinates.
bool QueueRaysLanes(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K, int x0,
                    int x1, int y0, int y1, float z_start, float z_end, Float4* out) {
  static_assert(kMaxLanes <= kQueueSlack, "Compressor::store writes a whole vector");
  const DF df;
  const DI di;
  const int w = x1 - x0, n = w * (y1 - y0);
  // Pixel k + l of the rectangle, row by row, in lane l: row (k + l) / w, computed in float,
  // which keeps the lanes out of memory. (k + l + 0.5) / w is at least 0.5 / w from an
  // integer; the float product's error is below (n / w) 2^-23, so exact while n < 2^22.
  if (n >= (1 << 22)) return false;
  const float inv_voxel = 1.0f / params.voxel_size_m;
  const VF zs = hn::Set(df, z_start), ze = hn::Set(df, z_end);
  const VF cx = hn::Set(df, K.cx), cy = hn::Set(df, K.cy);
  const VF fx = hn::Set(df, K.fx), fy = hn::Set(df, K.fy);
  const VF iv = hn::Set(df, inv_voxel), zero = hn::Zero(df);
  const VI lane = hn::Iota(di, 0);
  const VF inv_w = hn::Set(df, 1.0f / static_cast<float>(w));
  const VI wi = hn::Set(di, w);
  const int lanes_n = static_cast<int>(hn::Lanes(df));
  float* const to_start[3] = {queue.sx.data(), queue.sy.data(), queue.sz.data()};
  float* const to_dir[3] = {queue.dx.data(), queue.dy.data(), queue.dz.data()};
  for (int k = 0; k < n; k += lanes_n) {
    const MF lanes = hn::FirstN(df, static_cast<std::size_t>(n - k));
    const VI index = hn::Add(hn::Set(di, k), lane);
    const VI row =
        hn::ConvertTo(di, hn::Mul(hn::Add(hn::ConvertTo(df, index), hn::Set(df, 0.5f)), inv_w));
    const VI xi = hn::Add(hn::Set(di, x0), hn::Sub(index, hn::Mul(row, wi)));
    const VI yi = hn::Add(hn::Set(di, y0), row);
    // kf_backproject(K, u, v, z): ((u - cx) / fx * z, (v - cy) / fy * z, z).
    const VF rx = hn::Div(hn::Sub(hn::ConvertTo(df, xi), cx), fx);
    const VF ry = hn::Div(hn::Sub(hn::ConvertTo(df, yi), cy), fy);
    const Vec3 s_W = pose_apply(T_W_C, {{hn::Mul(rx, zs), hn::Mul(ry, zs), zs}});
    const Vec3 e_W = pose_apply(T_W_C, {{hn::Mul(rx, ze), hn::Mul(ry, ze), ze}});
    Vec3 start, diff;
    for (int a = 0; a < 3; ++a) {
      start.v[a] = hn::Mul(s_W.v[a], iv);
      diff.v[a] = hn::Sub(hn::Mul(e_W.v[a], iv), start.v[a]);
    }
    const VF length = length3(diff);
    const MF valid = hn::And(lanes, hn::Gt(length, zero));
    const VF inv_length = hn::Div(hn::Set(df, 1.0f), length);
    const VI pixel = hn::Add(xi, hn::Mul(yi, hn::Set(di, K.width)));
    // The queue's arrays have a vector of slack: Compressor::store writes whole vectors.
    const int q = queue.count;
    const Compressor<> compress(valid);
    for (int a = 0; a < 3; ++a) {
      compress.store(start.v[a], df, to_start[a] + q);
      compress.store(hn::Mul(diff.v[a], inv_length), df, to_dir[a] + q);
    }
    compress.store(length, df, queue.length.data() + q);
    queue.count += static_cast<int>(compress.store(pixel, di, queue.pixel.data() + q));
    if (const MF none = hn::AndNot(valid, lanes); !hn::AllFalse(df, none)) {
      alignas(64) int32_t where[kMaxLanes];
      hn::Store(pixel, di, where);
      for_each_lane(none, [&](int l) { out[where[l]] = Float4{}; });
    }
  }
  return true;
}

}  // namespace kf::cpu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace kf::cpu {

HWY_EXPORT(QueueRaysLanes);

void RayQueue::reset(int capacity) {
  const std::size_t n = static_cast<std::size_t>(capacity) + kQueueSlack;
  if (pixel.size() < n) {
    for (std::vector<float>* v : {&sx, &sy, &sz, &dx, &dy, &dz, &length}) v->resize(n);
    pixel.resize(n);
  }
  count = 0;
}

void RayQueue::push(const Ray& ray, int pixel_index) {
  const int k = count++;
  sx[k] = ray.start.x;
  sy[k] = ray.start.y;
  sz[k] = ray.start.z;
  dx[k] = ray.dir.x;
  dy[k] = ray.dir.y;
  dz[k] = ray.dir.z;
  length[k] = ray.length;
  pixel[k] = pixel_index;
}

void queue_rays_scalar(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K,
                       int x0, int x1, int y0, int y1, float z_start, float z_end, Float4* out) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const int pixel = y * K.width + x;
      Ray ray;
      if (ray_setup(params, T_W_C, K, static_cast<float>(x), static_cast<float>(y), z_start, z_end,
                    &ray))
        queue.push(ray, pixel);
      else
        out[pixel] = Float4{};
    }
}

void queue_rays(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K, int x0,
                int x1, int y0, int y1, float z_start, float z_end, Float4* out) {
  if (simd_use_scalar() || !HWY_DYNAMIC_DISPATCH(QueueRaysLanes)(queue, params, T_W_C, K, x0, x1,
                                                                 y0, y1, z_start, z_end, out))
    queue_rays_scalar(queue, params, T_W_C, K, x0, x1, y0, y1, z_start, z_end, out);
}

}  // namespace kf::cpu
#endif  // HWY_ONCE
