// Depth Fusion on the CPU: one task per run of visible blocks. Per voxel the arithmetic is
// shared/tsdf_update.h's (kf_voxel_pixel, kf_tsdf_accepts, kf_tsdf_update); with AVX-512 it is
// done for 16 voxels at once (two x-rows of a block), each lane doing exactly the scalar float
// operations in the same order, so the voxels come out bit for bit as the scalar loop (and the
// OpenCL kernel) leaves them. Colour, when fused, is updated per accepted voxel with
// kf_color_update.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/shared/combined.h"
#include "knobfusion/shared/tsdf_update.h"

#if defined(__AVX512F__)
#define KF_FUSION_AVX512 1
// GCC 12's _mm512_undefined_* initialise a variable from itself (a -Wuninitialized false
// positive wherever those intrinsics are inlined).
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#endif

namespace kf {

namespace {

struct FusionInputs {
  kf_pose T_C_W;
  kf_intrinsics K;
  const float* depth;
  const Rgb8* color;  // null: depth only
  float voxel_m, mu_m;
  int max_weight;
};

// Where the Combined kernel's selection keys go (keys == nullptr: plain fusion): the smallest
// key per pixel (shared/combined.h), kept in a per-thread buffer, so no atomics are needed.
struct KeySink {
  std::uint64_t* keys = nullptr;
  int slot = 0;
  void keep(int pixel, std::uint64_t key) const {
    std::uint64_t& k = keys[pixel];
    k = std::min(k, key);
  }
};

void fuse_color(const FusionInputs& in, kf_voxel_rgb* rgb, int local, int pixel, float eta) {
  const Rgb8 c = in.color[pixel];
  rgb[local] = kf_color_update(rgb[local], eta, in.mu_m, c.r, c.g, c.b, in.max_weight);
}

#if !KF_FUSION_AVX512
// The loop as the OpenCL kernel states it, one voxel at a time.
void fuse_block(const FusionInputs& in, const kf_hash_entry& e, kf_voxel* block, kf_voxel_rgb* rgb,
                const KeySink& sink) {
  const int vx0 = e.x * KF_BLOCK_SIZE, vy0 = e.y * KF_BLOCK_SIZE, vz0 = e.z * KF_BLOCK_SIZE;
  for (int z = 0; z < KF_BLOCK_SIZE; ++z)
    for (int y = 0; y < KF_BLOCK_SIZE; ++y)
      for (int x = 0; x < KF_BLOCK_SIZE; ++x) {
        const kf_float3 p_W = kf_f3(static_cast<float>(vx0 + x) * in.voxel_m,
                                    static_cast<float>(vy0 + y) * in.voxel_m,
                                    static_cast<float>(vz0 + z) * in.voxel_m);
        float z_C;
        const int pixel = kf_voxel_pixel(in.K, in.T_C_W, p_W, &z_C);
        if (pixel < 0) continue;
        const float d = in.depth[pixel];
        if (!kf_tsdf_accepts(d, z_C, in.mu_m)) continue;
        const int local = kf_voxel_linear(x, y, z);
        block[local] = kf_tsdf_update(block[local], d - z_C, in.mu_m, in.max_weight);
        if (rgb != nullptr) fuse_color(in, rgb, local, pixel, d - z_C);
        if (sink.keys != nullptr && kf_combined_candidate(d - z_C, in.mu_m))
          sink.keep(pixel,
                    kf_combined_key(block[local].sdf, kf_combined_voxel_id_of(sink.slot, local)));
      }
}
#endif

#if KF_FUSION_AVX512

// Lanes 0..15: voxels x = l & 7 of rows y0 + (l >> 3), i.e. 16 consecutive voxels of a block.
void fuse_block(const FusionInputs& in, const kf_hash_entry& e, kf_voxel* block, kf_voxel_rgb* rgb,
                const KeySink& sink) {
  const __m512i lane = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i lane_x = _mm512_and_si512(lane, _mm512_set1_epi32(7));
  const __m512i lane_y = _mm512_srli_epi32(lane, 3);
  const __m512 voxel = _mm512_set1_ps(in.voxel_m);
  const float* m = in.T_C_W.m;
  __m512 R[12];
  for (int i = 0; i < 12; ++i) R[i] = _mm512_set1_ps(m[i]);
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f), half = _mm512_set1_ps(0.5f);
  const __m512 fx = _mm512_set1_ps(in.K.fx), fy = _mm512_set1_ps(in.K.fy);
  const __m512 cx = _mm512_set1_ps(in.K.cx), cy = _mm512_set1_ps(in.K.cy);
  const __m512 u_max = _mm512_set1_ps(static_cast<float>(in.K.width - 2));
  const __m512 v_max = _mm512_set1_ps(static_cast<float>(in.K.height - 2));
  const __m512i width = _mm512_set1_epi32(in.K.width);
  const __m512 mu = _mm512_set1_ps(in.mu_m), minus_mu = _mm512_set1_ps(-in.mu_m);
  const __m512 sdf_scale = _mm512_set1_ps(KF_SDF_SCALE);
  const __m512 inv_sdf_scale = _mm512_set1_ps(1.0f / KF_SDF_SCALE);
  const __m512i max_w = _mm512_set1_epi32(in.max_weight);
  // p_W.x per lane: (float)(vx0 + x) * voxel.
  const __m512 p_x = _mm512_mul_ps(
      _mm512_cvtepi32_ps(_mm512_add_epi32(_mm512_set1_epi32(e.x * 8), lane_x)), voxel);
  for (int z = 0; z < KF_BLOCK_SIZE; ++z) {
    const __m512 p_z = _mm512_set1_ps(static_cast<float>(e.z * KF_BLOCK_SIZE + z) * in.voxel_m);
    for (int y0 = 0; y0 < KF_BLOCK_SIZE; y0 += 2) {
      const __m512 p_y = _mm512_mul_ps(
          _mm512_cvtepi32_ps(_mm512_add_epi32(_mm512_set1_epi32(e.y * 8 + y0), lane_y)), voxel);
      // kf_pose_apply: ((m0 x + m1 y) + m2 z) + m3, without contraction.
      auto row = [&](int r) {
        return _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(R[4 * r], p_x),
                                                         _mm512_mul_ps(R[4 * r + 1], p_y)),
                                           _mm512_mul_ps(R[4 * r + 2], p_z)),
                             R[4 * r + 3]);
      };
      const __m512 c_x = row(0), c_y = row(1), c_z = row(2);
      // kf_project + kf_pixel_inside.
      const __mmask16 in_front = _mm512_cmp_ps_mask(c_z, zero, _CMP_NLE_UQ);  // !(z <= 0)
      if (in_front == 0) continue;
      const __m512 inv_z = _mm512_div_ps(one, c_z);
      const __m512 u = _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(fx, c_x), inv_z), cx);
      const __m512 v = _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(fy, c_y), inv_z), cy);
      const __mmask16 outside =
          _mm512_cmp_ps_mask(u, one, _CMP_LT_OQ) | _mm512_cmp_ps_mask(u, u_max, _CMP_GT_OQ) |
          _mm512_cmp_ps_mask(v, one, _CMP_LT_OQ) | _mm512_cmp_ps_mask(v, v_max, _CMP_GT_OQ);
      const __mmask16 inside = in_front & static_cast<__mmask16>(~outside);
      if (inside == 0) continue;
      const __m512i pixel =
          _mm512_add_epi32(_mm512_cvttps_epi32(_mm512_add_ps(u, half)),
                           _mm512_mullo_epi32(_mm512_cvttps_epi32(_mm512_add_ps(v, half)), width));
      const __m512 d = _mm512_mask_i32gather_ps(zero, inside, pixel, in.depth, 4);
      // kf_tsdf_accepts: d > 0 && d - z >= -mu.
      const __m512 eta = _mm512_sub_ps(d, c_z);
      const __mmask16 accept = inside & _mm512_cmp_ps_mask(d, zero, _CMP_GT_OQ) &
                               _mm512_cmp_ps_mask(eta, minus_mu, _CMP_GE_OQ);
      if (accept == 0) continue;
      // kf_tsdf_update on the 16 voxels (sdf: low 16 bits, w: next 8, pad: top 8).
      kf_voxel* at = block + kf_voxel_linear(0, y0, z);
      const __m512i raw = _mm512_loadu_si512(at);
      const __m512 old_sdf = _mm512_mul_ps(
          _mm512_cvtepi32_ps(_mm512_srai_epi32(_mm512_slli_epi32(raw, 16), 16)), inv_sdf_scale);
      const __m512i old_w = _mm512_and_si512(_mm512_srli_epi32(raw, 16), _mm512_set1_epi32(0xff));
      const __m512 ratio = _mm512_div_ps(eta, mu);
      // KF_FMIN(1, ratio) = (1 < ratio || ratio != ratio) ? 1 : ratio.
      const __m512 new_f = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(one, ratio, _CMP_LT_OQ) |
                                                    _mm512_cmp_ps_mask(ratio, ratio, _CMP_UNORD_Q),
                                                ratio, one);
      const __m512 w_f = _mm512_cvtepi32_ps(old_w);
      const __m512 fused =
          _mm512_div_ps(_mm512_add_ps(_mm512_mul_ps(w_f, old_sdf), new_f), _mm512_add_ps(w_f, one));
      // kf_sdf_from_float: round half away from zero, then (short).
      const __m512 scaled = _mm512_mul_ps(fused, sdf_scale);
      const __m512 rounded =
          _mm512_mask_blend_ps(_mm512_cmp_ps_mask(scaled, zero, _CMP_GE_OQ),
                               _mm512_sub_ps(scaled, half), _mm512_add_ps(scaled, half));
      const __m512i sdf = _mm512_and_si512(_mm512_cvttps_epi32(rounded), _mm512_set1_epi32(0xffff));
      const __m512i w1 = _mm512_add_epi32(old_w, _mm512_set1_epi32(1));
      const __m512i w =
          _mm512_and_si512(_mm512_mask_blend_epi32(_mm512_cmplt_epi32_mask(w1, max_w), max_w, w1),
                           _mm512_set1_epi32(0xff));
      const __m512i pad = _mm512_and_si512(raw, _mm512_set1_epi32(static_cast<int>(0xff000000u)));
      const __m512i updated = _mm512_or_si512(_mm512_or_si512(sdf, _mm512_slli_epi32(w, 16)), pad);
      _mm512_mask_storeu_epi32(at, accept, updated);
      if (sink.keys != nullptr) {  // kf_combined_candidate: |eta| <= mu
        const __mmask16 candidate = accept & _mm512_cmp_ps_mask(_mm512_abs_ps(eta), mu, _CMP_LE_OQ);
        if (candidate != 0) {
          alignas(64) int pixels[16], sdfs[16];
          _mm512_store_si512(pixels, pixel);
          _mm512_store_si512(sdfs, sdf);
          const int base = kf_voxel_linear(0, y0, z);
          for (unsigned bits = candidate; bits != 0; bits &= bits - 1) {
            const int l = __builtin_ctz(bits);
            sink.keep(pixels[l], kf_combined_key(static_cast<short>(sdfs[l]),
                                                 kf_combined_voxel_id_of(sink.slot, base + l)));
          }
        }
      }
      if (rgb != nullptr) {
        alignas(64) int pixels[16];
        alignas(64) float etas[16];
        _mm512_store_si512(pixels, pixel);
        _mm512_store_ps(etas, eta);
        const int base = kf_voxel_linear(0, y0, z);
        for (unsigned bits = accept; bits != 0; bits &= bits - 1) {
          const int l = __builtin_ctz(bits);
          fuse_color(in, rgb, base + l, pixels[l], etas[l]);
        }
      }
    }
  }
}

#endif

}  // namespace

namespace {

FusionInputs fusion_inputs(const TsdfMap& map, const MapFrame& frame) {
  const kf_map_params params = map.params();
  FusionInputs in;
  in.T_C_W = to_kf_pose(frame.T_W_C.inverse());
  in.K = to_kf_intrinsics(frame.K);
  in.depth = frame.depth_m->data();
  in.color = frame.color != nullptr ? frame.color->data() : nullptr;
  in.voxel_m = params.voxel_size_m;
  in.mu_m = params.mu_m;
  in.max_weight = params.max_weight;
  return in;
}

// Fuses the blocks of `slots`; with `key_buffers`, each thread also keeps its own smallest
// Combined key per pixel.
void fuse_blocks(TsdfMap& map, const std::vector<int>& slots, const FusionInputs& in,
                 tbb::enumerable_thread_specific<std::vector<std::uint64_t>>* key_buffers,
                 std::size_t pixels) {
  kf_voxel_rgb* colors = in.color != nullptr ? map.colors() : nullptr;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, slots.size(), 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      KeySink sink;
                      if (key_buffers != nullptr) {
                        std::vector<std::uint64_t>& mine = key_buffers->local();
                        if (mine.size() != pixels) mine.assign(pixels, KF_COMBINED_NO_KEY);
                        sink.keys = mine.data();
                      }
                      for (std::size_t i = range.begin(); i < range.end(); ++i) {
                        const kf_hash_entry e = map.entries()[slots[i]];
                        kf_voxel_rgb* rgb =
                            colors != nullptr
                                ? colors + static_cast<std::size_t>(e.ptr) * KF_BLOCK_VOXELS
                                : nullptr;
                        sink.slot = slots[i];
                        fuse_block(in, e, map.block(e.ptr), rgb, sink);
                      }
                    });
}

}  // namespace

void cpu_integrate_blocks(TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame) {
  fuse_blocks(map, slots, fusion_inputs(map, frame), nullptr, 0);
}

void cpu_integrate_blocks_with_keys(
    TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame,
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>>& thread_keys,
    std::vector<std::uint64_t>& keys) {
  const std::size_t pixels = static_cast<std::size_t>(frame.K.width) * frame.K.height;
  for (std::vector<std::uint64_t>& mine : thread_keys) mine.assign(pixels, KF_COMBINED_NO_KEY);
  fuse_blocks(map, slots, fusion_inputs(map, frame), &thread_keys, pixels);
  // The minimum is the same whichever thread saw which voxel: merge the threads' keys.
  keys.assign(pixels, KF_COMBINED_NO_KEY);
  for (const std::vector<std::uint64_t>& mine : thread_keys)
    for (std::size_t i = 0; i < pixels; ++i) keys[i] = std::min(keys[i], mine[i]);
}

}  // namespace kf
