// Depth Fusion's block loop in lanes, written once with Google Highway and compiled for every
// target (SSE4: 4 floats, AVX2: 8, AVX-512: 16); HWY_DYNAMIC_DISPATCH runs the one
// core/simd_target.hpp chose. Each lane is one voxel and does exactly the float operations of
// cpu_fusion.cpp's scalar fuse_block (kf_voxel_pixel, kf_tsdf_accepts, kf_tsdf_update) in the
// same order and association, with no contraction, so the voxels come out bit for bit as there:
//   - kf_pose_apply's ((m0 x + m1 y) + m2 z) + m3: the z-independent m0 x + m1 y of a block's
//     64 (x, y) columns is computed once per block, then + m2 z + m3 per slice (lane_ops-inl.h's
//     pose_row_xy and pose_row_finish);
//   - KF_FMIN (kf_host_fmin) as lane_fmin, kf_sdf_from_float's round half away from zero;
//   - the depth gather reads pixel 0 for lanes that are not inside the image (Highway 1.0.3 has
//     no masked gather) and those lanes are dropped by the accept mask.
// Colour (kf_color_update) and the Combined keys are done per accepted lane, in lane order.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/cpu/cpu_fusion_lanes.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/cpu/cpu_fusion_lanes.hpp"
#include "knobfusion/core/lane_ops-inl.h"
#include "knobfusion/shared/combined.h"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void FuseBlocksLanes(const FusionInputs& in, const FusionBlocks& blocks, std::uint64_t* keys) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));

  const float* m = in.T_C_W.m;
  const VF m0 = hn::Set(df, m[0]), m1 = hn::Set(df, m[1]), m2 = hn::Set(df, m[2]);
  const VF m3 = hn::Set(df, m[3]), m4 = hn::Set(df, m[4]), m5 = hn::Set(df, m[5]);
  const VF m6 = hn::Set(df, m[6]), m7 = hn::Set(df, m[7]), m8 = hn::Set(df, m[8]);
  const VF m9 = hn::Set(df, m[9]), m10 = hn::Set(df, m[10]), m11 = hn::Set(df, m[11]);
  const VF voxel = hn::Set(df, in.voxel_m);
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), half = hn::Set(df, 0.5f);
  const LaneIntrinsics K(in.K);
  const VF u_max = hn::Set(df, static_cast<float>(in.K.width - 2));
  const VF v_max = hn::Set(df, static_cast<float>(in.K.height - 2));
  const VI width = hn::Set(di, in.K.width);
  const VF mu = hn::Set(df, in.mu_m), minus_mu = hn::Set(df, -in.mu_m);
  const VF sdf_scale = hn::Set(df, KF_SDF_SCALE);
  const VI max_w = hn::Set(di, in.max_weight);
  const VI lane = hn::Iota(di, 0);
  const VI seven = hn::Set(di, 7), one_i = hn::Set(di, 1), byte = hn::Set(di, 0xff);
  const VI low16 = hn::Set(di, 0xffff), pad_bits = hn::Set(di, static_cast<int>(0xff000000u));

  // m0 x + m1 y (and the other two rows') of the 64 (x, y) columns of the current block.
  HWY_ALIGN float xy_terms[3][KF_BLOCK_SIZE * KF_BLOCK_SIZE];
  HWY_ALIGN std::int32_t pixels[HWY_MAX_BYTES / sizeof(float)];
  HWY_ALIGN std::int32_t sdfs[HWY_MAX_BYTES / sizeof(float)];
  HWY_ALIGN float etas[HWY_MAX_BYTES / sizeof(float)];

  for (std::size_t b = 0; b < blocks.count; ++b) {
    const int slot = blocks.slots[b];
    const kf_hash_entry e = blocks.entries[slot];
    kf_voxel* block = blocks.voxels + static_cast<std::size_t>(e.ptr) * KF_BLOCK_VOXELS;
    kf_voxel_rgb* rgb = blocks.colors != nullptr
                            ? blocks.colors + static_cast<std::size_t>(e.ptr) * KF_BLOCK_VOXELS
                            : nullptr;
    const VI vx0 = hn::Set(di, e.x * KF_BLOCK_SIZE), vy0 = hn::Set(di, e.y * KF_BLOCK_SIZE);
    for (int i = 0; i < KF_BLOCK_SIZE * KF_BLOCK_SIZE; i += N) {
      // Column i + lane: x = l & 7, y = l >> 3; p_W = (float)(v0 + x) * voxel as the scalar.
      const VI l = hn::Add(lane, hn::Set(di, i));
      const VF p_x = hn::Mul(hn::ConvertTo(df, hn::Add(vx0, hn::And(l, seven))), voxel);
      const VF p_y = hn::Mul(hn::ConvertTo(df, hn::Add(vy0, hn::ShiftRight<3>(l))), voxel);
      hn::Store(pose_row_xy(m0, m1, p_x, p_y), df, xy_terms[0] + i);
      hn::Store(pose_row_xy(m4, m5, p_x, p_y), df, xy_terms[1] + i);
      hn::Store(pose_row_xy(m8, m9, p_x, p_y), df, xy_terms[2] + i);
    }
    for (int z = 0; z < KF_BLOCK_SIZE; ++z) {
      const VF p_z = hn::Set(df, static_cast<float>(e.z * KF_BLOCK_SIZE + z) * in.voxel_m);
      const VF z0 = hn::Mul(m2, p_z), z1 = hn::Mul(m6, p_z), z2 = hn::Mul(m10, p_z);
      for (int i = 0; i < KF_BLOCK_SIZE * KF_BLOCK_SIZE; i += N) {
        const int local0 = z * KF_BLOCK_SIZE * KF_BLOCK_SIZE + i;  // kf_voxel_linear(x, y, z)
        // kf_pose_apply.
        const Vec3 c{{pose_row_finish(hn::Load(df, xy_terms[0] + i), z0, m3),
                      pose_row_finish(hn::Load(df, xy_terms[1] + i), z1, m7),
                      pose_row_finish(hn::Load(df, xy_terms[2] + i), z2, m11)}};
        const VF c_z = c.v[2];
        // kf_project (z <= 0: behind) + kf_pixel_inside, as the positive test: the same for
        // every number, and a NaN (a non-finite pose) is outside rather than an index.
        const auto [u, v] = project(K, c);
        const auto inside =
            hn::And(hn::And(hn::Gt(c_z, zero), hn::And(hn::Ge(u, one), hn::Le(u, u_max))),
                    hn::And(hn::Ge(v, one), hn::Le(v, v_max)));
        if (hn::AllFalse(df, inside)) continue;
        const VI pixel = hn::Add(hn::ConvertTo(di, hn::Add(u, half)),
                                 hn::Mul(hn::ConvertTo(di, hn::Add(v, half)), width));
        // Lanes outside read pixel 0 (always in the image); the accept mask drops them.
        const VF d = hn::GatherIndex(df, in.depth, hn::IfThenElseZero(to_i(inside), pixel));
        // kf_tsdf_accepts: d > 0 && d - z >= -mu.
        const VF eta = hn::Sub(d, c_z);
        const auto accept = hn::And(inside, hn::And(hn::Gt(d, zero), hn::Ge(eta, minus_mu)));
        if (hn::AllFalse(df, accept)) continue;
        // kf_tsdf_update on the lanes' voxels (sdf: low 16 bits, w: next 8, pad: top 8).
        std::int32_t* at = reinterpret_cast<std::int32_t*>(block + local0);
        const VI raw = hn::LoadU(di, at);
        const VF old_sdf = sdf_to_float(raw);
        const VI old_w = hn::And(hn::ShiftRight<16>(raw), byte);
        const VF ratio = hn::Div(eta, mu);
        const VF new_f = lane_fmin(one, ratio);  // KF_FMIN(1, ratio)
        const VF w_f = hn::ConvertTo(df, old_w);
        const VF fused = hn::Div(hn::Add(hn::Mul(w_f, old_sdf), new_f), hn::Add(w_f, one));
        // kf_sdf_from_float: round half away from zero, then (short).
        const VF scaled = hn::Mul(fused, sdf_scale);
        const VF rounded =
            hn::IfThenElse(hn::Ge(scaled, zero), hn::Add(scaled, half), hn::Sub(scaled, half));
        const VI sdf = hn::And(hn::ConvertTo(di, rounded), low16);
        const VI w1 = hn::Add(old_w, one_i);
        const VI w = hn::IfThenElse(hn::Lt(w1, max_w), w1, max_w);
        const VI updated =
            hn::Or(hn::Or(sdf, hn::ShiftLeft<16>(hn::And(w, byte))), hn::And(raw, pad_bits));
        hn::BlendedStore(updated, to_i(accept), di, at);
        if (keys != nullptr) {  // kf_combined_candidate: |eta| <= mu
          const auto candidate = hn::And(accept, hn::Le(hn::Abs(eta), mu));
          if (!hn::AllFalse(df, candidate)) {
            hn::Store(pixel, di, pixels);
            hn::Store(sdf, di, sdfs);
            for_each_lane(candidate, [&](int k) {
              std::uint64_t& key = keys[pixels[k]];
              key = std::min(key, kf_combined_key(static_cast<short>(sdfs[k]),
                                                  kf_combined_voxel_id_of(slot, local0 + k)));
            });
          }
        }
        if (rgb != nullptr) {
          hn::Store(pixel, di, pixels);
          hn::Store(eta, df, etas);
          for_each_lane(accept,
                        [&](int k) { fuse_color(in, rgb, local0 + k, pixels[k], etas[k]); });
        }
      }
    }
  }
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace kf {

HWY_EXPORT(FuseBlocksLanes);

void fuse_blocks_lanes(const FusionInputs& in, const FusionBlocks& blocks, std::uint64_t* keys) {
  HWY_DYNAMIC_DISPATCH(FuseBlocksLanes)(in, blocks, keys);
}

}  // namespace kf
#endif
