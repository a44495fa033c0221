/* The paper's Combined kernel (Algorithm 1): fusion that also produces, per pixel, the surface
 * point of the voxel with the smallest |sdf| that projects there, replacing a separate ray
 * cast. The selection is made race-free with one 64-bit key per pixel,
 *   key = |sdf| (fixed point, high 32 bits) | voxel id (low 32 bits),
 * kept by atomic minimum: the smallest |sdf| wins and equal |sdf| break ties by voxel id, so
 * the result does not depend on the order voxels are visited. (The paper's voxels raced on a
 * projection map of |sdf| alone; the sdf_race knob keeps that variant.) */
#ifndef KF_SHARED_COMBINED_H
#define KF_SHARED_COMBINED_H

#include "knobfusion/shared/projection.h"
#include "knobfusion/shared/tsdf_update.h"

#define KF_COMBINED_NO_KEY ((kf_ulong)0xffffffffffffffffUL)

/* A voxel takes part when it was just updated close to the surface: |eta| <= mu. */
KF_FN int kf_combined_candidate(float eta, float mu) {
  return KF_FABS(eta) <= mu;
}

KF_FN kf_ulong kf_combined_key(short sdf, kf_uint voxel_id) {
  const kf_uint magnitude = (kf_uint)(sdf < 0 ? -(int)sdf : (int)sdf);
  return ((kf_ulong)magnitude << 32) | (kf_ulong)voxel_id;
}

KF_FN kf_uint kf_combined_voxel_id(kf_ulong key) {
  return (kf_uint)(key & 0xffffffffUL);
}

/* The surface point of a selected voxel: its centre (camera frame p_C) moved along the viewing
 * ray to camera depth z + sdf * mu, where the TSDF says the surface is (Algorithm 1, line 16:
 * c_z <- c_z + d). Returns it in the world frame. */
KF_FN kf_float3 kf_combined_point(kf_float3 centre_W, float sdf, float mu, kf_pose T_C_W,
                                  kf_pose T_W_C) {
  const kf_float3 p_C = kf_pose_apply(T_C_W, centre_W);
  const float scale = (p_C.z + sdf * mu) / p_C.z;
  return kf_pose_apply(T_W_C, kf_scale3(p_C, scale));
}

KF_FN kf_uint kf_combined_voxel_id_of(int slot, int index) {
  return (kf_uint)slot * KF_BLOCK_VOXELS + (kf_uint)index;
}

/* The point a pixel's key selects (0 when the pixel has none). */
KF_FN int kf_combined_resolve(kf_ulong key, KF_GLOBAL const kf_hash_entry* entries,
                              KF_GLOBAL const kf_voxel* voxels, kf_map_params params, kf_pose T_C_W,
                              kf_pose T_W_C, kf_float3* p_W) {
  if (key == KF_COMBINED_NO_KEY) return 0;
  const kf_uint id = kf_combined_voxel_id(key);
  const kf_hash_entry e = entries[id / KF_BLOCK_VOXELS];
  const int index = (int)(id % KF_BLOCK_VOXELS);
  const kf_voxel v = voxels[e.ptr * KF_BLOCK_VOXELS + index];
  const int x = index & 7, y = (index >> 3) & 7, z = index >> 6;
  const kf_float3 centre = kf_f3((float)(e.x * KF_BLOCK_SIZE + x) * params.voxel_size_m,
                                 (float)(e.y * KF_BLOCK_SIZE + y) * params.voxel_size_m,
                                 (float)(e.z * KF_BLOCK_SIZE + z) * params.voxel_size_m);
  *p_W = kf_combined_point(centre, kf_sdf_to_float(v.sdf), params.mu_m, T_C_W, T_W_C);
  return 1;
}

/* The host's post-pass of the paper: a pixel (x, y) of the point map (w > 0: a point) without
 * a point whose 3x3 neighbourhood has at least 4 gets their mean (the voxels are sparser than
 * the pixels up close); border pixels are left alone. Returns 1 and writes *out when filled. */
KF_FN int kf_combined_fill_hole(KF_GLOBAL const kf_float4* points, int width, int height, int x,
                                int y, kf_float3* out) {
  if (points[x + y * width].w > 0.0f || x < 1 || y < 1 || x > width - 2 || y > height - 2) return 0;
  kf_float3 sum = kf_f3(0.0f, 0.0f, 0.0f);
  int count = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const kf_float4 q = points[x + dx + (y + dy) * width];
      if ((dx == 0 && dy == 0) || !(q.w > 0.0f)) continue;
      sum = kf_add3(sum, kf_f3(q.x, q.y, q.z));
      ++count;
    }
  if (count < 4) return 0;
  *out = kf_scale3(sum, 1.0f / (float)count);
  return 1;
}

KF_FN int kf_combined_imin(int a, int b) {
  return a < b ? a : b;
}
KF_FN int kf_combined_imax(int a, int b) {
  return a > b ? a : b;
}
KF_FN int kf_combined_iabs(int a) {
  return a < 0 ? -a : a;
}

/* Camera depth of a selected world point (w > 0; 0 for none), the input of the splat. */
KF_FN float kf_combined_camera_depth(float x, float y, float z, float w, kf_pose T_C_W) {
  if (!(w > 0.0f)) return 0.0f;
  return T_C_W.m[8] * x + T_C_W.m[9] * y + T_C_W.m[10] * z + T_C_W.m[11];
}

/* Our alternative to that fill, for close range, where a 1 cm voxel spans several pixels
 * (fx * voxel / z) and the one-pixel-per-voxel map is mostly holes: every selected point, at
 * camera depth z_j, covers the pixels within r_j = min(max_radius, 0.75 fx voxel / z_j)
 * (Chebyshev distance) of its own pixel, i.e. 1.5 times its half footprint, so neighbouring
 * voxels' splats overlap. A pixel takes the tent-weighted (1 - d / (r_j + 1)) mean depth of
 * the splats of the front-most surface covering it (those within mu of the nearest), on its
 * own ray: the model map becomes a dense, smooth depth map whose normals (central
 * differences) are usable by the tracker. */

/* r_j of a selected point at camera depth z > 0 (computed once per point, not once per pixel
 * it may cover: a division saved up to (2 max_radius + 1)^2 times). */
KF_FN float kf_combined_splat_radius(float z, float fx, float voxel_m, int max_radius) {
  return KF_FMIN((float)max_radius, 0.75f * fx * voxel_m / z);
}

/* The window term at pixel (u, v): its selected depth (0: none, or outside the image) and, in
 * *r, its radius. Read without a branch. */
KF_FN float kf_combined_splat_term(KF_GLOBAL const float* z_map, KF_GLOBAL const float* r_map,
                                   int width, int height, int u, int v, float* r) {
  const int inside = u >= 0 && u < width && v >= 0 && v < height;
  const int at = inside ? u + v * width : 0;
  *r = inside ? r_map[at] : 0.0f;
  return inside ? z_map[at] : 0.0f;
}

/* The splatted depth at (x, y): `z_map` holds each pixel's selected camera depth (0: none),
 * `r_map` its kf_combined_splat_radius where z > 0. Returns 0 when no splat covers (x, y).
 * The window loops have the same trip counts for every pixel and no branches (a pixel outside
 * the image is a term that adds nothing: work-items in lock-step on a GPU); the terms are summed
 * in row-major window order. PoCL still runs these loops per work-item, unvectorised: on CPU
 * devices the OpenCL backend runs the row kernel combined_splat_rows instead (same bits). */
KF_FN float kf_combined_splat_depth(KF_GLOBAL const float* z_map, KF_GLOBAL const float* r_map,
                                    int width, int height, int x, int y, float mu_m,
                                    int max_radius) {
  float z_front = 1e30f;
  for (int dv = -max_radius; dv <= max_radius; ++dv)
    for (int du = -max_radius; du <= max_radius; ++du) {
      float r;
      const float z = kf_combined_splat_term(z_map, r_map, width, height, x + du, y + dv, &r);
      const float d = (float)kf_combined_imax(kf_combined_iabs(du), kf_combined_iabs(dv));
      z_front = (z > 0.0f && d <= r && z < z_front) ? z : z_front;
    }
  if (z_front >= 1e30f) return 0.0f;
  float sum_wz = 0.0f, sum_w = 0.0f;
  for (int dv = -max_radius; dv <= max_radius; ++dv)
    for (int du = -max_radius; du <= max_radius; ++du) {
      float r;
      const float z = kf_combined_splat_term(z_map, r_map, width, height, x + du, y + dv, &r);
      const float d = (float)kf_combined_imax(kf_combined_iabs(du), kf_combined_iabs(dv));
      const int take = z > 0.0f && z <= z_front + mu_m && d <= r;
      const float w = 1.0f - d / (r + 1.0f);
      sum_wz += take ? w * z : 0.0f;
      sum_w += take ? w : 0.0f;
    }
  return sum_wz / sum_w;
}

/* kf_combined_splat_depth for every pixel of row y at once, the form a CPU vectorises: for each
 * window offset (in that function's order) the row's pixels are updated together, an innermost
 * loop over x without branches. Each pixel sees the same terms in the same order as
 * kf_combined_splat_depth (out-of-image terms add nothing), so the depths are the same to the
 * bit. `front` and `sum_w` are `width` floats of scratch; on return `sum_wz` holds the row's
 * depths (0: no splat covers the pixel). */
KF_FN void kf_combined_splat_row(KF_GLOBAL const float* z_map, KF_GLOBAL const float* r_map,
                                 int width, int height, int y, float mu_m, int max_radius,
                                 KF_GLOBAL float* front, KF_GLOBAL float* sum_wz,
                                 KF_GLOBAL float* sum_w) {
  const int v0 = kf_combined_imax(y - max_radius, 0);
  const int v1 = kf_combined_imin(y + max_radius, height - 1);
  for (int x = 0; x < width; ++x) {
    front[x] = 1e30f;
    sum_wz[x] = 0.0f;
    sum_w[x] = 0.0f;
  }
  /* pass 0: the front-most covering depth; pass 1: the tent-weighted sums of its surface */
  for (int pass = 0; pass < 2; ++pass)
    for (int v = v0; v <= v1; ++v)
      for (int du = -max_radius; du <= max_radius; ++du) {
        const float d = (float)kf_combined_imax(kf_combined_iabs(du), kf_combined_iabs(v - y));
        const int x0 = kf_combined_imax(0, -du), x1 = kf_combined_imin(width, width - du);
        const int row = v * width + du;
        if (pass == 0) {
          for (int x = x0; x < x1; ++x) {
            const float z = z_map[row + x], fr = front[x];
            front[x] = ((z > 0.0f) & (d <= r_map[row + x]) & (z < fr)) ? z : fr;
          }
        } else {
          for (int x = x0; x < x1; ++x) {
            const float z = z_map[row + x], r = r_map[row + x];
            const int take = (z > 0.0f) & (z <= front[x] + mu_m) & (d <= r);
            const float w = 1.0f - d / (r + 1.0f);
            sum_wz[x] += take ? w * z : 0.0f;
            sum_w[x] += take ? w : 0.0f;
          }
        }
      }
  for (int x = 0; x < width; ++x) sum_wz[x] = front[x] < 1e30f ? sum_wz[x] / sum_w[x] : 0.0f;
}

#endif /* KF_SHARED_COMBINED_H */
