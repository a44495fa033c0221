#pragma once
// AVX-512 forms of the per-element steps of the ray march, one ray per lane, each lane doing
// exactly the float operations of the scalar code it names (cpu_ray_march.hpp /
// shared/raycast.h), so that every lane's result has the same bits. Included only where
// __AVX512F__ is defined. Lanes outside the mask given may hold anything.
#include <immintrin.h>

#include "knobfusion/backend/cpu/cpu_ray_march.hpp"

namespace kf::cpu::avx512 {

using Mask = __mmask16;

struct Vec3 {
  __m512 v[3];
};

inline __m512 floor_ps(__m512 x) {
  return _mm512_roundscale_ps(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}

// kf_host_fmin / kf_host_fmax: (a < b || b != b) ? a : b, and the same with >.
inline __m512 lane_fmin(__m512 a, __m512 b) {
  const Mask keep_a = _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ) | _mm512_cmp_ps_mask(b, b, _CMP_UNORD_Q);
  return _mm512_mask_blend_ps(keep_a, b, a);
}
inline __m512 lane_fmax(__m512 a, __m512 b) {
  const Mask keep_a = _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ) | _mm512_cmp_ps_mask(b, b, _CMP_UNORD_Q);
  return _mm512_mask_blend_ps(keep_a, b, a);
}

// p + d * s (kf_add3(p, kf_scale3(d, s))).
inline Vec3 advance(const Vec3& p, const Vec3& d, __m512 s) {
  Vec3 out;
  for (int a = 0; a < 3; ++a) out.v[a] = _mm512_add_ps(p.v[a], _mm512_mul_ps(d.v[a], s));
  return out;
}

// kf_block_exit_distance(q, d).
inline __m512 block_exit_distance(const Vec3& q, const Vec3& d) {
  const __m512 bs = _mm512_set1_ps(static_cast<float>(KF_BLOCK_SIZE));
  const __m512 inv_bs = _mm512_set1_ps(1.0f / static_cast<float>(KF_BLOCK_SIZE));
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  __m512 t = _mm512_set1_ps(1e30f);
  for (int a = 0; a < 3; ++a) {
    // q / 8 == q * 0.125 exactly: the same real number, rounded once either way.
    const __m512 f = floor_ps(_mm512_mul_ps(q.v[a], inv_bs));
    const __m512 side = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(d.v[a], zero, _CMP_GT_OQ), one);
    const __m512 face = _mm512_sub_ps(_mm512_mul_ps(_mm512_add_ps(f, side), bs), q.v[a]);
    const Mask moving = _mm512_cmp_ps_mask(d.v[a], zero, _CMP_NEQ_UQ);
    t = _mm512_mask_mov_ps(t, moving, lane_fmin(t, _mm512_div_ps(face, d.v[a])));
  }
  return _mm512_add_ps(lane_fmax(t, zero), _mm512_set1_ps(0.01f));
}

// kf_find_block for the lanes of `lanes` (elsewhere -1). The bucket's entry is read for all
// lanes at once; lanes whose bucket holds another block with a chain behind it, or whose
// coordinates do not fit the entries' shorts, take the scalar kf_find_block.
inline __m512i find_blocks_hashed(Mask lanes, const __m512i b[3], const kf_hash_entry* entries,
                                  kf_map_params params) {
  static_assert(sizeof(kf_hash_entry) == 16, "four 32-bit words per entry");
  const __m512i lo16 = _mm512_set1_epi32(0xffff), none = _mm512_set1_epi32(-1);
  const __m512i zero = _mm512_setzero_si512();
  __m512i h = _mm512_mullo_epi32(b[0], _mm512_set1_epi32(73856093));
  h = _mm512_xor_si512(h, _mm512_mullo_epi32(b[1], _mm512_set1_epi32(19349669)));
  h = _mm512_xor_si512(h, _mm512_mullo_epi32(b[2], _mm512_set1_epi32(83492791)));
  const __m512i word = _mm512_slli_epi32(
      _mm512_and_si512(h, _mm512_set1_epi32(static_cast<int>(params.bucket_mask))), 2);
  // Each entry as two 64-bit halves {x y, z pad} and {offset, ptr}: 8 lanes per gather, then
  // the 32-bit fields separated (half the loads of a 32-bit gather per field).
  const long long* base = reinterpret_cast<const long long*>(entries);
  const __m512i half_index = _mm512_srli_epi32(word, 1);  // in 64-bit units: 2 per entry
  const __m256i lo = _mm512_castsi512_si256(half_index);
  const __m256i hi = _mm512_extracti32x8_epi32(half_index, 1);
  const __m256i next = _mm256_set1_epi32(1);
  const __mmask8 m_lo = static_cast<__mmask8>(lanes), m_hi = static_cast<__mmask8>(lanes >> 8);
  const __m512i empty = _mm512_set1_epi64(static_cast<long long>(0xffffffff00000000ull));
  const __m512i key_lo = _mm512_mask_i32gather_epi64(none, m_lo, lo, base, 8);
  const __m512i key_hi = _mm512_mask_i32gather_epi64(none, m_hi, hi, base, 8);
  const __m512i link_lo =
      _mm512_mask_i32gather_epi64(empty, m_lo, _mm256_add_epi32(lo, next), base, 8);
  const __m512i link_hi =
      _mm512_mask_i32gather_epi64(empty, m_hi, _mm256_add_epi32(hi, next), base, 8);
  const __m512i even = _mm512_set_epi32(30, 28, 26, 24, 22, 20, 18, 16, 14, 12, 10, 8, 6, 4, 2, 0);
  const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
  const __m512i xy = _mm512_permutex2var_epi32(key_lo, even, key_hi);
  const __m512i zp = _mm512_permutex2var_epi32(key_lo, odd, key_hi);
  const __m512i offset = _mm512_permutex2var_epi32(link_lo, even, link_hi);
  const __m512i ptr = _mm512_permutex2var_epi32(link_lo, odd, link_hi);
  Mask in_range = lanes;
  for (int a = 0; a < 3; ++a)
    in_range &= _mm512_cmpge_epi32_mask(b[a], _mm512_set1_epi32(-32768)) &
                _mm512_cmple_epi32_mask(b[a], _mm512_set1_epi32(32767));
  const __m512i key_xy = _mm512_or_si512(_mm512_and_si512(b[0], lo16), _mm512_slli_epi32(b[1], 16));
  const Mask same =
      in_range & _mm512_cmpeq_epi32_mask(xy, key_xy) &
      _mm512_cmpeq_epi32_mask(_mm512_and_si512(zp, lo16), _mm512_and_si512(b[2], lo16)) &
      _mm512_cmpge_epi32_mask(ptr, zero);
  __m512i out = _mm512_mask_mov_epi32(none, same, ptr);
  const Mask chained =
      (lanes & ~in_range) | (in_range & ~same & _mm512_cmpgt_epi32_mask(offset, zero));
  if (chained != 0) {
    alignas(64) int coords[3][16], found[16];
    for (int a = 0; a < 3; ++a) _mm512_store_si512(coords[a], b[a]);
    _mm512_store_si512(found, out);
    for (unsigned bits = chained; bits != 0; bits &= bits - 1) {
      const int l = __builtin_ctz(bits);
      found[l] = kf_find_block(entries, params, coords[0][l], coords[1][l], coords[2][l]);
    }
    out = _mm512_load_si512(found);
  }
  return out;
}

// kf_find_block for the lanes of `lanes` (elsewhere -1), from the grid when there is one:
// lanes outside its box are not allocated, those inside read their cell.
inline __m512i find_blocks(Mask lanes, const __m512i b[3], const BlockLookup& lookup) {
  const BlockGrid& g = lookup.grid;
  if (g.cells == nullptr) return find_blocks_hashed(lanes, b, lookup.entries, lookup.params);
  __m512i rel[3];
  Mask inside = lanes;
  for (int a = 0; a < 3; ++a) {
    rel[a] = _mm512_sub_epi32(b[a], _mm512_set1_epi32(g.origin[a]));
    inside = _mm512_mask_cmplt_epu32_mask(inside, rel[a], _mm512_set1_epi32(g.size[a]));
  }
  const __m512i cell = _mm512_add_epi32(
      rel[0], _mm512_add_epi32(_mm512_mullo_epi32(rel[1], _mm512_set1_epi32(g.stride_y)),
                               _mm512_mullo_epi32(rel[2], _mm512_set1_epi32(g.stride_z))));
  return _mm512_mask_i32gather_epi32(_mm512_set1_epi32(-1), inside, cell, g.cells, 4);
}

// kf_voxel's sdf (its low 16 bits) of the voxels at `index` (in voxels) for the lanes of
// `lanes`, the empty voxel's elsewhere; then kf_sdf_to_float.
inline __m512 gather_sdf(Mask lanes, __m512i index, const kf_voxel* voxels) {
  const __m512i raw =
      _mm512_mask_i32gather_epi32(_mm512_set1_epi32(KF_SDF_EMPTY), lanes, index, voxels, 4);
  return _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_srai_epi32(_mm512_slli_epi32(raw, 16), 16)),
                       _mm512_set1_ps(1.0f / KF_SDF_SCALE));
}

// VoxelReader::local_index: (v & 7) + 8 (v & 7) + 64 (v & 7).
inline __m512i local_index(const __m512i v[3]) {
  const __m512i seven = _mm512_set1_epi32(KF_BLOCK_SIZE - 1);
  return _mm512_or_si512(_mm512_and_si512(v[0], seven),
                         _mm512_or_si512(_mm512_slli_epi32(_mm512_and_si512(v[1], seven), 3),
                                         _mm512_slli_epi32(_mm512_and_si512(v[2], seven), 6)));
}

// Pool index of voxel `local` of block `ptr`.
inline __m512i voxel_index(__m512i ptr, __m512i local) {
  return _mm512_add_epi32(_mm512_slli_epi32(ptr, 9), local);
}

// VoxelReader::interpolated for the lanes of `lanes` whose 8 voxels lie in the block of
// floor(p), whose pool index is `ptr` (-1: not allocated, all 8 read as empty); the lanes done
// are returned in *done, the others are left to the scalar reader.
inline __m512 interpolated_in_block(Mask lanes, const Vec3& p, __m512i ptr, const kf_voxel* voxels,
                                    Mask* done) {
  __m512 f[3], a[3];
  __m512i v[3];
  const __m512i seven = _mm512_set1_epi32(KF_BLOCK_SIZE - 1);
  Mask inside = lanes;
  for (int i = 0; i < 3; ++i) {
    f[i] = floor_ps(p.v[i]);
    v[i] = _mm512_cvttps_epi32(f[i]);
    a[i] = _mm512_sub_ps(p.v[i], f[i]);
    inside &= _mm512_cmpneq_epi32_mask(_mm512_and_si512(v[i], seven), seven);
  }
  *done = inside;
  const Mask read = inside & _mm512_cmpge_epi32_mask(ptr, _mm512_setzero_si512());
  const __m512i corner = voxel_index(ptr, local_index(v));
  constexpr int kY = KF_BLOCK_SIZE, kZ = KF_BLOCK_SIZE * KF_BLOCK_SIZE;
  constexpr int kOffsets[8] = {0, 1, kY, kY + 1, kZ, kZ + 1, kZ + kY, kZ + kY + 1};
  __m512 s[8];
  for (int i = 0; i < 8; ++i)
    s[i] = gather_sdf(read, _mm512_add_epi32(corner, _mm512_set1_epi32(kOffsets[i])), voxels);
  auto lerp = [](__m512 lo, __m512 hi, __m512 t) {
    return _mm512_add_ps(lo, _mm512_mul_ps(t, _mm512_sub_ps(hi, lo)));
  };
  const __m512 x00 = lerp(s[0], s[1], a[0]), x10 = lerp(s[2], s[3], a[0]);
  const __m512 x01 = lerp(s[4], s[5], a[0]), x11 = lerp(s[6], s[7], a[0]);
  const __m512 y0v = lerp(x00, x10, a[1]), y1v = lerp(x01, x11, a[1]);
  return lerp(y0v, y1v, a[2]);
}

// VoxelReader::interpolated for the lanes of `lanes`, wherever their 8 voxels lie: `cached` /
// `cached_ptr` are a block and its pool index per lane (any block: used when it is the block
// of floor(p), else looked up); the neighbouring blocks a lane's voxels reach into are looked
// up for the lanes that need them.
inline __m512 interpolated_lanes(Mask lanes, const Vec3& p, const __m512i cached[3],
                                 __m512i cached_ptr, const BlockLookup& lookup,
                                 const kf_voxel* voxels) {
  const __m512i seven = _mm512_set1_epi32(KF_BLOCK_SIZE - 1), one = _mm512_set1_epi32(1);
  __m512 a[3];
  __m512i v[3], base[3];
  Mask straddle[3], other = 0;
  for (int i = 0; i < 3; ++i) {
    const __m512 f = floor_ps(p.v[i]);
    v[i] = _mm512_cvttps_epi32(f);
    a[i] = _mm512_sub_ps(p.v[i], f);
    base[i] = _mm512_srai_epi32(v[i], 3);
    straddle[i] = lanes & _mm512_cmpeq_epi32_mask(_mm512_and_si512(v[i], seven), seven);
    other |= lanes & _mm512_cmpneq_epi32_mask(base[i], cached[i]);
  }
  // ptr[o]: the pool index of block base + o (o's bits: +1 in x, y, z).
  __m512i ptr[8];
  ptr[0] = other != 0 ? _mm512_mask_mov_epi32(cached_ptr, other, find_blocks(other, base, lookup))
                      : cached_ptr;
  for (int o = 1; o < 8; ++o) {
    Mask need = lanes;
    __m512i b[3];
    for (int i = 0; i < 3; ++i) {
      const bool step = (o >> i) & 1;
      if (step) need &= straddle[i];
      b[i] = step ? _mm512_add_epi32(base[i], one) : base[i];
    }
    ptr[o] = need != 0 ? find_blocks(need, b, lookup) : _mm512_set1_epi32(-1);
  }
  __m512 s[8];
  // Unrolled, so that the eight gathers are in flight together (GCC kept a loop: 3 % slower).
#pragma GCC unroll 8
  for (int c = 0; c < 8; ++c) {  // corner c: +1 in x, y, z by its bits, as kf_read_sdf_interpolated
    __m512i w[3];
    Mask crosses[3];
    for (int i = 0; i < 3; ++i) {
      const bool step = (c >> i) & 1;
      w[i] = step ? _mm512_add_epi32(v[i], one) : v[i];
      crosses[i] = step ? straddle[i] : Mask(0);
    }
    __m512i corner_ptr = ptr[0];
    for (int o = 1; o < 8; ++o) {
      Mask m = lanes;
      for (int i = 0; i < 3; ++i) m &= ((o >> i) & 1) ? crosses[i] : Mask(~crosses[i]);
      if (m != 0) corner_ptr = _mm512_mask_mov_epi32(corner_ptr, m, ptr[o]);
    }
    const Mask read = lanes & _mm512_cmpge_epi32_mask(corner_ptr, _mm512_setzero_si512());
    s[c] = gather_sdf(read, voxel_index(corner_ptr, local_index(w)), voxels);
  }
  auto lerp = [](__m512 lo, __m512 hi, __m512 t) {
    return _mm512_add_ps(lo, _mm512_mul_ps(t, _mm512_sub_ps(hi, lo)));
  };
  const __m512 x00 = lerp(s[0], s[1], a[0]), x10 = lerp(s[2], s[3], a[0]);
  const __m512 x01 = lerp(s[4], s[5], a[0]), x11 = lerp(s[6], s[7], a[0]);
  const __m512 y0v = lerp(x00, x10, a[1]), y1v = lerp(x01, x11, a[1]);
  return lerp(y0v, y1v, a[2]);
}

}  // namespace kf::cpu::avx512
