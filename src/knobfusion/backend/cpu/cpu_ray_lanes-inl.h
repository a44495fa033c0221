// Lane forms (Google Highway, one copy per SIMD target) of the per-element steps of the ray
// march, one ray per lane, each lane doing exactly the float operations of the scalar code it
// names (cpu_ray_march.hpp / shared/raycast.h), so that every lane's result has the same bits
// on every target: IEEE add, mul, div, sqrt, floor and compares are the same in a lane as in a
// scalar register; no MulAdd, and NaN-aware compares where the scalar code has them. Works for
// any lane count (SSE4: 4 floats, AVX2: 8, AVX-512: 16). Lanes outside the mask given may hold
// anything.
//
// Included by cpu_ray_batch.cpp and cpu_ray_queue.cpp after <hwy/foreach_target.h>, once per
// target: hence Highway's per-target include guard instead of #pragma once.
#if defined(KF_BACKEND_CPU_RAY_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef KF_BACKEND_CPU_RAY_LANES_INL_H_
#undef KF_BACKEND_CPU_RAY_LANES_INL_H_
#else
#define KF_BACKEND_CPU_RAY_LANES_INL_H_
#endif

#include <hwy/highway.h>

#include <cstdint>

#include "knobfusion/backend/cpu/cpu_ray_march.hpp"
#include "knobfusion/core/lane_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::cpu::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The shared lane helpers (lane_ops-inl.h).
using kf::HWY_NAMESPACE::Compressor;
using kf::HWY_NAMESPACE::DF;
using kf::HWY_NAMESPACE::DI;
using kf::HWY_NAMESPACE::DU;
using kf::HWY_NAMESPACE::for_each_lane;
using kf::HWY_NAMESPACE::kMaxLanes;
using kf::HWY_NAMESPACE::lane_fmax;
using kf::HWY_NAMESPACE::lane_fmin;
using kf::HWY_NAMESPACE::lane_ne;
using kf::HWY_NAMESPACE::length3;
using kf::HWY_NAMESPACE::MF;
using kf::HWY_NAMESPACE::no_lanes;
using kf::HWY_NAMESPACE::pose_apply;
using kf::HWY_NAMESPACE::sdf_to_float;
using kf::HWY_NAMESPACE::to_f;
using kf::HWY_NAMESPACE::to_i;
using kf::HWY_NAMESPACE::Vec3;
using kf::HWY_NAMESPACE::VF;
using kf::HWY_NAMESPACE::VI;

// p + d * s (kf_add3(p, kf_scale3(d, s))).
HWY_INLINE Vec3 advance(const Vec3& p, const Vec3& d, VF s) {
  Vec3 out;
  for (int a = 0; a < 3; ++a) out.v[a] = hn::Add(p.v[a], hn::Mul(d.v[a], s));
  return out;
}

// kf_block_exit_distance(q, d).
HWY_INLINE VF block_exit_distance(const Vec3& q, const Vec3& d) {
  const DF df;
  const VF bs = hn::Set(df, static_cast<float>(KF_BLOCK_SIZE));
  const VF inv_bs = hn::Set(df, 1.0f / static_cast<float>(KF_BLOCK_SIZE));
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
  VF t = hn::Set(df, 1e30f);
  for (int a = 0; a < 3; ++a) {
    // q / 8 == q * 0.125 exactly: the same real number, rounded once either way.
    const VF f = hn::Floor(hn::Mul(q.v[a], inv_bs));
    const VF side = hn::IfThenElseZero(hn::Gt(d.v[a], zero), one);
    const VF face = hn::Sub(hn::Mul(hn::Add(f, side), bs), q.v[a]);
    t = hn::IfThenElse(lane_ne(d.v[a], zero), lane_fmin(t, hn::Div(face, d.v[a])), t);
  }
  return hn::Add(lane_fmax(t, zero), hn::Set(df, 0.01f));
}

// kf_find_block for the lanes of `lanes` (elsewhere -1). The bucket's entry is read for all
// lanes at once, its four 32-bit words {x | y << 16, z | pad << 16, offset, ptr} gathered
// separately (as the OpenCL RayVector form); lanes whose bucket holds another block with a
// chain behind it, or whose coordinates do not fit the entries' shorts, take the scalar
// kf_find_block.
HWY_INLINE VI find_blocks_hashed(MF lanes, const VI b[3], const kf_hash_entry* entries,
                                 kf_map_params params) {
  static_assert(sizeof(kf_hash_entry) == 16, "four 32-bit words per entry");
  const DI di;
  const VI lo16 = hn::Set(di, 0xffff), none = hn::Set(di, -1);
  // kf_hash_block: unsigned products, the same bits as the lanes' wrapping int products.
  VI h = hn::Mul(b[0], hn::Set(di, 73856093));
  h = hn::Xor(h, hn::Mul(b[1], hn::Set(di, 19349669)));
  h = hn::Xor(h, hn::Mul(b[2], hn::Set(di, 83492791)));
  h = hn::And(h, hn::Set(di, static_cast<int32_t>(params.bucket_mask)));
  // Inactive lanes read entry 0 (no masked gather in Highway 1.0.3); their words are unused.
  const VI word = hn::ShiftLeft<2>(hn::IfThenElseZero(to_i(lanes), h));
  const int32_t* words = reinterpret_cast<const int32_t*>(entries);
  const VI xy = hn::GatherIndex(di, words, word);
  const VI zp = hn::GatherIndex(di, words, hn::Add(word, hn::Set(di, 1)));
  const VI offset = hn::GatherIndex(di, words, hn::Add(word, hn::Set(di, 2)));
  const VI ptr = hn::GatherIndex(di, words, hn::Add(word, hn::Set(di, 3)));
  MF in_range = lanes;
  for (int a = 0; a < 3; ++a)
    in_range =
        hn::And(in_range,
                to_f(hn::And(hn::Gt(b[a], hn::Set(di, -32769)), hn::Lt(b[a], hn::Set(di, 32768)))));
  const VI key_xy = hn::Or(hn::And(b[0], lo16), hn::ShiftLeft<16>(b[1]));
  const MF same = hn::And(
      in_range,
      to_f(hn::And(hn::And(hn::Eq(xy, key_xy), hn::Eq(hn::And(zp, lo16), hn::And(b[2], lo16))),
                   hn::Gt(ptr, none))));
  VI out = hn::IfThenElse(to_i(same), ptr, none);
  const MF chained = hn::And(
      lanes, hn::Or(hn::Not(in_range), hn::AndNot(same, to_f(hn::Gt(offset, hn::Zero(di))))));
  if (!hn::AllFalse(DF(), chained)) {
    alignas(64) int32_t coords[3][kMaxLanes], found[kMaxLanes];
    for (int a = 0; a < 3; ++a) hn::Store(b[a], di, coords[a]);
    hn::Store(out, di, found);
    for_each_lane(chained, [&](int l) {
      found[l] = kf_find_block(entries, params, coords[0][l], coords[1][l], coords[2][l]);
    });
    out = hn::Load(di, found);
  }
  return out;
}

// kf_find_block for the lanes of `lanes` (elsewhere -1), from the grid when there is one:
// lanes outside its box are not allocated, those inside read their cell (BlockGrid::cell_of).
HWY_INLINE VI find_blocks(MF lanes, const VI b[3], const BlockLookup& lookup) {
  const BlockGrid& g = lookup.grid;
  if (g.cells == nullptr) return find_blocks_hashed(lanes, b, lookup.entries, lookup.params);
  const DI di;
  const DU du;
  VI rel[3];
  MF inside = lanes;
  for (int a = 0; a < 3; ++a) {
    rel[a] = hn::Sub(b[a], hn::Set(di, g.origin[a]));
    // Unsigned: negative offsets are outside too.
    inside = hn::And(inside,
                     hn::RebindMask(DF(), hn::Lt(hn::BitCast(du, rel[a]),
                                                 hn::Set(du, static_cast<uint32_t>(g.size[a])))));
  }
  const VI cell = hn::Add(rel[0], hn::Add(hn::Mul(rel[1], hn::Set(di, g.stride_y)),
                                          hn::Mul(rel[2], hn::Set(di, g.stride_z))));
  const hn::Mask<DI> in = to_i(inside);
  return hn::IfThenElse(in, hn::GatherIndex(di, g.cells, hn::IfThenElseZero(in, cell)),
                        hn::Set(di, -1));
}

// kf_voxel's sdf (its low 16 bits) of the voxels at `index` (in voxels) for the lanes of
// `lanes`, the empty voxel's elsewhere; then kf_sdf_to_float.
HWY_INLINE VF gather_sdf(MF lanes, VI index, const kf_voxel* voxels) {
  const DI di;
  const hn::Mask<DI> in = to_i(lanes);
  const VI word =
      hn::GatherIndex(di, reinterpret_cast<const int32_t*>(voxels), hn::IfThenElseZero(in, index));
  return sdf_to_float(hn::IfThenElse(in, word, hn::Set(di, KF_SDF_EMPTY)));
}

// VoxelReader::local_index: (v & 7) + 8 (v & 7) + 64 (v & 7).
HWY_INLINE VI local_index(const VI v[3]) {
  const DI di;
  const VI seven = hn::Set(di, KF_BLOCK_SIZE - 1);
  return hn::Or(hn::And(v[0], seven), hn::Or(hn::ShiftLeft<3>(hn::And(v[1], seven)),
                                             hn::ShiftLeft<6>(hn::And(v[2], seven))));
}

// Pool index of voxel `local` of block `ptr`.
HWY_INLINE VI voxel_index(VI ptr, VI local) {
  return hn::Add(hn::ShiftLeft<9>(ptr), local);
}

// (int)floor(x), and floor division by 8 of it (kf_block_of).
HWY_INLINE VI floor_to_int(VF x) {
  return hn::ConvertTo(DI(), hn::Floor(x));
}
HWY_INLINE VI block_of(VI v) {
  return hn::ShiftRight<3>(v);
}

// VoxelReader::trilinear, lane by lane.
HWY_INLINE VF trilinear(const VF s[8], const VF a[3]) {
  auto lerp = [](VF lo, VF hi, VF t) { return hn::Add(lo, hn::Mul(t, hn::Sub(hi, lo))); };
  const VF x00 = lerp(s[0], s[1], a[0]), x10 = lerp(s[2], s[3], a[0]);
  const VF x01 = lerp(s[4], s[5], a[0]), x11 = lerp(s[6], s[7], a[0]);
  const VF y0v = lerp(x00, x10, a[1]), y1v = lerp(x01, x11, a[1]);
  return lerp(y0v, y1v, a[2]);
}

// VoxelReader::interpolated for the lanes of `lanes`, wherever their 8 voxels lie: `cached` /
// `cached_ptr` are a block and its pool index per lane (any block: used when it is the block
// of floor(p), else looked up); the neighbouring blocks a lane's voxels reach into are looked
// up for the lanes that need them.
HWY_INLINE VF interpolated_lanes(MF lanes, const Vec3& p, const VI cached[3], VI cached_ptr,
                                 const BlockLookup& lookup, const kf_voxel* voxels) {
  const DF df;
  const DI di;
  const VI seven = hn::Set(di, KF_BLOCK_SIZE - 1), one = hn::Set(di, 1);
  VF a[3];
  VI v[3], base[3];
  MF straddle[3], other = no_lanes();
  for (int i = 0; i < 3; ++i) {
    const VF f = hn::Floor(p.v[i]);
    v[i] = hn::ConvertTo(di, f);
    a[i] = hn::Sub(p.v[i], f);
    base[i] = block_of(v[i]);
    straddle[i] = hn::And(lanes, to_f(hn::Eq(hn::And(v[i], seven), seven)));
    other = hn::Or(other, hn::And(lanes, hn::Not(to_f(hn::Eq(base[i], cached[i])))));
  }
  // ptr[o]: the pool index of block base + o (o's bits: +1 in x, y, z).
  VI ptr[8];
  ptr[0] = hn::AllFalse(df, other)
               ? cached_ptr
               : hn::IfThenElse(to_i(other), find_blocks(other, base, lookup), cached_ptr);
  for (int o = 1; o < 8; ++o) {
    MF need = lanes;
    VI b[3];
    for (int i = 0; i < 3; ++i) {
      const bool step = (o >> i) & 1;
      if (step) need = hn::And(need, straddle[i]);
      b[i] = step ? hn::Add(base[i], one) : base[i];
    }
    ptr[o] = hn::AllFalse(df, need) ? hn::Set(di, -1) : find_blocks(need, b, lookup);
  }
  VF s[8];
  // Unrolled, so that the eight gathers are in flight together.
#pragma GCC unroll 8
  for (int c = 0; c < 8; ++c) {  // corner c: +1 in x, y, z by its bits, as kf_read_sdf_interpolated
    VI w[3];
    for (int i = 0; i < 3; ++i) w[i] = ((c >> i) & 1) ? hn::Add(v[i], one) : v[i];
    // The corner lies in block base + o, o: the axes of c on which the lane straddles.
    VI corner_ptr = ptr[0];
    for (int o = 1; o < 8; ++o) {
      if ((o & ~c) != 0) continue;  // a step the corner does not take
      MF m = lanes;
      for (int i = 0; i < 3; ++i)
        if ((c >> i) & 1) m = ((o >> i) & 1) ? hn::And(m, straddle[i]) : hn::AndNot(straddle[i], m);
      if (!hn::AllFalse(df, m)) corner_ptr = hn::IfThenElse(to_i(m), ptr[o], corner_ptr);
    }
    const MF read = hn::And(lanes, to_f(hn::Gt(corner_ptr, hn::Set(di, -1))));
    s[c] = gather_sdf(read, voxel_index(corner_ptr, local_index(w)), voxels);
  }
  return trilinear(s, a);
}

}  // namespace kf::cpu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // KF_BACKEND_CPU_RAY_LANES_INL_H_
