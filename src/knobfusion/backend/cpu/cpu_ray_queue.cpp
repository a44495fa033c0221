#include "knobfusion/backend/cpu/cpu_ray_batch.hpp"

#if defined(__AVX512F__) && defined(__BMI2__)
#define KF_RAY_QUEUE_AVX512 1
// GCC 12's _mm512_undefined_* initialise a variable from itself, which -Wuninitialized
// reports wherever those intrinsics are inlined (a known false positive).
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "knobfusion/backend/cpu/cpu_ray_lanes_avx512.hpp"
#endif

// The ray queue and the set-up of its rays (kf_cast_ray's first phase).
namespace kf::cpu {

void RayQueue::reset(int capacity) {
  const std::size_t n = static_cast<std::size_t>(capacity) + 16;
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

#if KF_RAY_QUEUE_AVX512

using avx512::Mask;
using avx512::Vec3;

void queue_rays(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K, int x0,
                int x1, int y0, int y1, float z_start, float z_end, Float4* out) {
  const int w = x1 - x0, n = w * (y1 - y0);
  const float inv_voxel = 1.0f / params.voxel_size_m;
  const __m512 zs = _mm512_set1_ps(z_start), ze = _mm512_set1_ps(z_end);
  const __m512 cx = _mm512_set1_ps(K.cx), cy = _mm512_set1_ps(K.cy);
  const __m512 fx = _mm512_set1_ps(K.fx), fy = _mm512_set1_ps(K.fy);
  const __m512 iv = _mm512_set1_ps(inv_voxel), zero = _mm512_setzero_ps();
  // kf_pose_apply: ((m0 x + m1 y) + m2 z) + m3.
  auto apply = [&](const Vec3& p) {
    Vec3 out_W;
    for (int r = 0; r < 3; ++r) {
      const float* m = T_W_C.m + 4 * r;
      __m512 acc = _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[0]), p.v[0]),
                                 _mm512_mul_ps(_mm512_set1_ps(m[1]), p.v[1]));
      acc = _mm512_add_ps(acc, _mm512_mul_ps(_mm512_set1_ps(m[2]), p.v[2]));
      out_W.v[r] = _mm512_add_ps(acc, _mm512_set1_ps(m[3]));
    }
    return out_W;
  };
  // Pixel k + l of the rectangle, row by row, in lane l: row (k + l) / w, computed in float,
  // which keeps the lanes out of memory. (k + l + 0.5) / w is at least 0.5 / w from an
  // integer; the float product's error is below (n / w) 2^-23, so exact while n < 2^22.
  if (n >= (1 << 22)) {
    queue_rays_scalar(queue, params, T_W_C, K, x0, x1, y0, y1, z_start, z_end, out);
    return;
  }
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512 inv_w = _mm512_set1_ps(1.0f / static_cast<float>(w));
  const __m512i wi = _mm512_set1_epi32(w);
  for (int k = 0; k < n; k += 16) {
    const Mask lanes = n - k >= 16 ? Mask(0xffff) : Mask((1u << (n - k)) - 1);
    const __m512i index = _mm512_add_epi32(_mm512_set1_epi32(k), lane);
    const __m512i row = _mm512_cvttps_epi32(
        _mm512_mul_ps(_mm512_add_ps(_mm512_cvtepi32_ps(index), _mm512_set1_ps(0.5f)), inv_w));
    const __m512i xi = _mm512_add_epi32(_mm512_set1_epi32(x0),
                                        _mm512_sub_epi32(index, _mm512_mullo_epi32(row, wi)));
    const __m512i yi = _mm512_add_epi32(_mm512_set1_epi32(y0), row);
    // kf_backproject(K, u, v, z): ((u - cx) / fx * z, (v - cy) / fy * z, z).
    const __m512 rx = _mm512_div_ps(_mm512_sub_ps(_mm512_cvtepi32_ps(xi), cx), fx);
    const __m512 ry = _mm512_div_ps(_mm512_sub_ps(_mm512_cvtepi32_ps(yi), cy), fy);
    const Vec3 s_W = apply({{_mm512_mul_ps(rx, zs), _mm512_mul_ps(ry, zs), zs}});
    const Vec3 e_W = apply({{_mm512_mul_ps(rx, ze), _mm512_mul_ps(ry, ze), ze}});
    Vec3 start, diff;
    for (int a = 0; a < 3; ++a) {
      start.v[a] = _mm512_mul_ps(s_W.v[a], iv);
      diff.v[a] = _mm512_sub_ps(_mm512_mul_ps(e_W.v[a], iv), start.v[a]);
    }
    const __m512 length = _mm512_sqrt_ps(_mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(diff.v[0], diff.v[0]), _mm512_mul_ps(diff.v[1], diff.v[1])),
        _mm512_mul_ps(diff.v[2], diff.v[2])));
    const Mask valid = lanes & _mm512_cmp_ps_mask(length, zero, _CMP_GT_OQ);
    const __m512 inv_length = _mm512_div_ps(_mm512_set1_ps(1.0f), length);
    const __m512i pixel = _mm512_add_epi32(xi, _mm512_mullo_epi32(yi, _mm512_set1_epi32(K.width)));
    const int q = queue.count;
    for (int a = 0; a < 3; ++a) {
      float* to_start = (a == 0 ? queue.sx : a == 1 ? queue.sy : queue.sz).data() + q;
      float* to_dir = (a == 0 ? queue.dx : a == 1 ? queue.dy : queue.dz).data() + q;
      _mm512_mask_compressstoreu_ps(to_start, valid, start.v[a]);
      _mm512_mask_compressstoreu_ps(to_dir, valid, _mm512_mul_ps(diff.v[a], inv_length));
    }
    _mm512_mask_compressstoreu_ps(queue.length.data() + q, valid, length);
    _mm512_mask_compressstoreu_epi32(queue.pixel.data() + q, valid, pixel);
    queue.count += __builtin_popcount(valid);
    if (const Mask none = lanes & ~valid; none != 0) {
      alignas(64) int where[16];
      _mm512_store_si512(where, pixel);
      for (unsigned bits = none; bits != 0; bits &= bits - 1)
        out[where[__builtin_ctz(bits)]] = Float4{};
    }
  }
}

#else

void queue_rays(RayQueue& queue, kf_map_params params, kf_pose T_W_C, kf_intrinsics K, int x0,
                int x1, int y0, int y1, float z_start, float z_end, Float4* out) {
  queue_rays_scalar(queue, params, T_W_C, K, x0, x1, y0, y1, z_start, z_end, out);
}

#endif

}  // namespace kf::cpu
