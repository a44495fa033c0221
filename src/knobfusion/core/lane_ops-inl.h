// The lane helpers every lane file (CPU backend, map, tracking) shares (Google Highway, one
// copy per SIMD target): each one does the float operations of the scalar function it names, in
// the same order and association (explicit Mul then Add, no MulAdd, exact Div and Sqrt, the
// scalar's compares with their NaN outcomes), so that every lane holds the scalar's bits on
// every target, for any lane count (SSE4 / NEON: 4 floats, AVX2: 8, AVX-512: 16).
//
// Include it after <hwy/foreach_target.h>; it is re-included once per target, hence Highway's
// per-target include guard rather than #pragma once. Code in another namespace than
// kf::HWY_NAMESPACE (the ray casting's kf::cpu::HWY_NAMESPACE) names what it uses with
// using-declarations.
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "knobfusion/shared/types.h"  // include guard of its own: outside the toggle guard

#if defined(KF_CORE_LANE_OPS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef KF_CORE_LANE_OPS_INL_H_
#undef KF_CORE_LANE_OPS_INL_H_
#else
#define KF_CORE_LANE_OPS_INL_H_
#endif

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
// One mask type for float and int lanes (the same lanes): int compares are rebound to it.
using MF = hn::Mask<DF>;

// The most lanes of this target (a compile-time bound for lane arrays).
inline constexpr int kMaxLanes = static_cast<int>(HWY_LANES(float));
static_assert(kMaxLanes <= 64, "mask bits are kept in a uint64_t");

// ---- Masks ----

// No lane (Highway 1.0.3 has no MaskFalse).
HWY_INLINE MF no_lanes() {
  return hn::MaskFromVec(hn::Zero(DF()));
}

HWY_INLINE MF to_f(hn::Mask<DI> m) {
  return hn::RebindMask(DF(), m);
}
HWY_INLINE hn::Mask<DI> to_i(MF m) {
  return hn::RebindMask(DI(), m);
}

// The mask as bits, lane l in bit l.
HWY_INLINE uint64_t mask_bits(MF m) {
  uint8_t bytes[8] = {};
  hn::StoreMaskBits(DF(), m, bytes);
  uint64_t bits;
  std::memcpy(&bits, bytes, sizeof bits);
  return bits;
}

// fn(l) for each lane l of `m`, in lane order (the lanes that take a scalar path).
template <class Fn>
HWY_INLINE void for_each_lane(MF m, Fn&& fn) {
  for (uint64_t bits = mask_bits(m); bits != 0; bits &= bits - 1)
    fn(static_cast<int>(hwy::Num0BitsBelowLS1Bit_Nonzero64(bits)));
}

// ---- Compress: the lanes of a mask first, in lane order ----

// A table of lane orders, one per mask: the lanes of the mask, then the others. Per lane its
// source lane (kLanes > 4, for TableLookupLanes) or its 4 source bytes (kLanes == 4, for
// TableLookupBytes).
template <int kLanes>
struct CompressTable {
  static constexpr int kEntry = kLanes == 4 ? 16 : kLanes;
  using Index = std::conditional_t<kLanes == 4, uint8_t, int32_t>;
  alignas(64) Index order[1 << kLanes][kEntry] = {};
  constexpr CompressTable() {
    for (int m = 0; m < (1 << kLanes); ++m) {
      int k = 0;
      for (int pass = 0; pass < 2; ++pass)  // the lanes of m, then the others
        for (int l = 0; l < kLanes; ++l)
          if (((m >> l) & 1) == (pass == 0 ? 1 : 0)) {
            if constexpr (kLanes == 4) {
              for (int b = 0; b < 4; ++b) order[m][4 * k + b] = static_cast<Index>(4 * l + b);
            } else {
              order[m][k] = l;
            }
            ++k;
          }
    }
  }
};
template <int kLanes>
inline constexpr CompressTable<kLanes> kCompressTable{};

// Highway's Compress (the lanes of `mask` first, in lane order; lanes after them hold the
// others) with the mask's permutation found once for any number of float or int vectors. Not
// Highway 1.0.3's own Compress / CompressStore on AVX2 and SSE4, which with GCC 12 copy their
// 1 KB table onto the stack at every call (BM_RaycastO3 on AVX2 was no faster than the scalar
// march, and 9 copies per ICP chunk took half of the row's time): a static table of lane
// orders instead. On AVX-512 the register form of vcompress (cheap) and a plain store, not the
// compress-to-memory that Highway's CompressStore uses there (microcoded on AMD Zen 4).
template <int kLanes = kMaxLanes>
class Compressor {
  static constexpr bool kTable =
      !(HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3) && (kLanes == 4 || kLanes == 8);
  using DOrder = std::conditional_t<kLanes == 4, hn::Repartition<uint8_t, DF>, DI>;

 public:
  explicit Compressor(MF mask) : mask_(mask) {
    if constexpr (kTable)
      order_ = hn::Load(DOrder(), kCompressTable<kLanes>.order[mask_bits(mask)]);
  }

  template <class V>
  HWY_INLINE V operator()(V v) const {
    const hn::DFromV<V> d;
    if constexpr (!kTable) {
      return hn::Compress(v, hn::RebindMask(d, mask_));
    } else if constexpr (kLanes == 4) {
      const hn::Repartition<uint8_t, decltype(d)> d8;
      return hn::BitCast(d, hn::TableLookupBytes(hn::BitCast(d8, v), order_));
    } else {
      return hn::TableLookupLanes(v, hn::IndicesFromVec(d, order_));
    }
  }

  // How many lanes the mask has.
  HWY_INLINE std::size_t count() const { return hn::CountTrue(DF(), mask_); }

  // CompressStore: the mask's lanes of v stored to p in lane order, and whatever lanes after
  // them up to a whole vector (p needs room for one); returns their count.
  template <class D, class V>
  HWY_INLINE std::size_t store(V v, D d, hn::TFromD<D>* p) const {
    hn::StoreU((*this)(v), d, p);
    return count();
  }

 private:
  MF mask_;
  hn::Vec<DOrder> order_ = hn::Zero(DOrder());  // used with kTable
};

// ---- Floats with the scalar code's NaN outcomes ----

// kf_host_fmin (KF_FMIN): (a < b || b != b) ? a : b.
HWY_INLINE VF lane_fmin(VF a, VF b) {
  return hn::IfThenElse(hn::Or(hn::Lt(a, b), hn::IsNaN(b)), a, b);
}
// kf_host_fmax (KF_FMAX): (a > b || b != b) ? a : b.
HWY_INLINE VF lane_fmax(VF a, VF b) {
  return hn::IfThenElse(hn::Or(hn::Gt(a, b), hn::IsNaN(b)), a, b);
}

// The scalar a != b (true for NaN): Highway's Ne is the ordered compare on AVX2 and AVX-512.
HWY_INLINE MF lane_ne(VF a, VF b) {
  return hn::Not(hn::Eq(a, b));
}

// ---- Rows ----

// row + x0, or, where fewer than a vector's lanes are left in the row, those elements copied to
// `tail` and padded with zeros (for depth: holes), so that a whole vector can be loaded.
template <class T, std::size_t N>
HWY_INLINE const T* row_or_padded_tail(const T* row, int x0, int width, T (&tail)[N]) {
  static_assert(N >= static_cast<std::size_t>(kMaxLanes), "room for a whole vector");
  const int left = width - x0;
  if (left >= static_cast<int>(hn::Lanes(DF()))) return row + x0;
  std::memset(tail, 0, sizeof(tail));
  std::memcpy(tail, row + x0, static_cast<std::size_t>(left) * sizeof(T));
  return tail;
}

// ---- 3-vectors and poses ----

// A kf_float3 per lane, as components.
struct Vec3 {
  VF v[3];
};

// kf_dot3: (ax bx + ay by) + az bz.
HWY_INLINE VF dot3(const Vec3& a, const Vec3& b) {
  return hn::Add(hn::Add(hn::Mul(a.v[0], b.v[0]), hn::Mul(a.v[1], b.v[1])),
                 hn::Mul(a.v[2], b.v[2]));
}

// kf_length3: sqrt(kf_dot3(a, a)).
HWY_INLINE VF length3(const Vec3& a) {
  return hn::Sqrt(dot3(a, a));
}

// The first two terms of a row of kf_pose_apply / kf_pose_rotate: m0 x + m1 y.
HWY_INLINE VF pose_row_xy(VF m0, VF m1, VF x, VF y) {
  return hn::Add(hn::Mul(m0, x), hn::Mul(m1, y));
}
// A row of kf_pose_apply from them: ((m0 x + m1 y) + m2 z) + m3, m2_z = m2 z (Depth Fusion
// computes m0 x + m1 y once per column of a block and m2 z once per slice).
HWY_INLINE VF pose_row_finish(VF xy, VF m2_z, VF m3) {
  return hn::Add(hn::Add(xy, m2_z), m3);
}

// kf_pose_rotate(T, p): row r (m0 x + m1 y) + m2 z, m = T.m + 4 r.
HWY_INLINE Vec3 pose_rotate(const kf_pose& T, const Vec3& p) {
  const DF d;
  Vec3 out;
  for (int r = 0; r < 3; ++r) {
    const float* m = T.m + 4 * r;
    out.v[r] = hn::Add(pose_row_xy(hn::Set(d, m[0]), hn::Set(d, m[1]), p.v[0], p.v[1]),
                       hn::Mul(hn::Set(d, m[2]), p.v[2]));
  }
  return out;
}

// kf_pose_apply(T, p): row r ((m0 x + m1 y) + m2 z) + m3, m = T.m + 4 r.
HWY_INLINE Vec3 pose_apply(const kf_pose& T, const Vec3& p) {
  const DF d;
  Vec3 out;
  for (int r = 0; r < 3; ++r) {
    const float* m = T.m + 4 * r;
    out.v[r] = pose_row_finish(pose_row_xy(hn::Set(d, m[0]), hn::Set(d, m[1]), p.v[0], p.v[1]),
                               hn::Mul(hn::Set(d, m[2]), p.v[2]), hn::Set(d, m[3]));
  }
  return out;
}

// ---- Projection ----

// kf_intrinsics' fx, fy, cx, cy in every lane.
struct LaneIntrinsics {
  VF fx, fy, cx, cy;
  explicit LaneIntrinsics(const kf_intrinsics& K)
      : fx(hn::Set(DF(), K.fx)),
        fy(hn::Set(DF(), K.fy)),
        cx(hn::Set(DF(), K.cx)),
        cy(hn::Set(DF(), K.cy)) {}
};

// kf_project's u, v (the caller tests z <= 0): inv_z = 1 / z, u = (fx x) inv_z + cx, v = (fy y)
// inv_z + cy.
struct LaneUV {
  VF u, v;
};
HWY_INLINE LaneUV project(const LaneIntrinsics& K, const Vec3& p) {
  const VF inv_z = hn::Div(hn::Set(DF(), 1.0f), p.v[2]);
  return {hn::Add(hn::Mul(hn::Mul(K.fx, p.v[0]), inv_z), K.cx),
          hn::Add(hn::Mul(hn::Mul(K.fy, p.v[1]), inv_z), K.cy)};
}

// ---- Voxels ----

// kf_sdf_to_float of each lane's voxel word (kf_voxel: sdf in its low 16 bits, a short):
// (float)sdf * (1 / KF_SDF_SCALE).
HWY_INLINE VF sdf_to_float(VI word) {
  static_assert(sizeof(kf_voxel) == 4, "one 32-bit word per voxel, sdf in its low half");
  return hn::Mul(hn::ConvertTo(DF(), hn::ShiftRight<16>(hn::ShiftLeft<16>(word))),
                 hn::Set(DF(), 1.0f / KF_SDF_SCALE));
}

// ---- Residual weights (shared/icp.h) ----

// kf_huber_weight(r, delta) for delta > 0 (the callers test delta <= 0, off, once): 1 inside
// +-delta, delta / |r| outside.
HWY_INLINE VF huber_weight(VF r, VF delta) {
  const VF a = hn::Abs(r);
  return hn::IfThenElse(hn::Le(a, delta), hn::Set(DF(), 1.0f), hn::Div(delta, a));
}

// A weight folded into a term as kf_icp_point_term and kf_photometric_term fold it: J[6] and r
// scaled by sqrt(w) in the lanes where w < 1 (a NaN weight leaves the term unscaled).
HWY_INLINE void fold_weight(VF w, VF* J, VF& r) {
  const VF one = hn::Set(DF(), 1.0f);
  const MF scaled = hn::Lt(w, one);
  const VF s = hn::Sqrt(hn::IfThenElse(scaled, w, one));
  for (int i = 0; i < 6; ++i) J[i] = hn::IfThenElse(scaled, hn::Mul(J[i], s), J[i]);
  r = hn::IfThenElse(scaled, hn::Mul(r, s), r);
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // KF_CORE_LANE_OPS_INL_H_
