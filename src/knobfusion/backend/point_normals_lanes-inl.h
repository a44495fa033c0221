// Highway lane code shared by the point-map normals (backend/point_map_normals.cpp) and the
// depth and model pyramids (tracking/depth_pyramid.cpp): Float4 rows as components and
// shared/raycast.h's kf_point_map_normal with its float operations in the same order, one
// pixel per lane, so every target gives the scalar function's bits. Include it after
// <hwy/foreach_target.h> (it is re-included once per target, hence the toggle guard rather
// than #pragma once), from code compiled without floating-point contraction (as the shared/
// math is).
#include "knobfusion/backend/raycast_types.hpp"  // Float4 (#pragma once: outside the guard)

#if defined(KF_BACKEND_POINT_NORMALS_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef KF_BACKEND_POINT_NORMALS_LANES_INL_H_
#undef KF_BACKEND_POINT_NORMALS_LANES_INL_H_
#else
#define KF_BACKEND_POINT_NORMALS_LANES_INL_H_
#endif

#include <hwy/highway.h>

#include "knobfusion/core/lane_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Lanes(DF()) points (or normals), one per lane, as components.
struct PointLanes {
  VF x, y, z, w;
};

// Lanes(DF()) consecutive Float4s.
HWY_INLINE PointLanes load_points(const Float4* p) {
  const DF d;
  PointLanes v;
  hn::LoadInterleaved4(d, &p->x, v.x, v.y, v.z, v.w);
  return v;
}

// Writes Lanes(DF()) consecutive Float4s.
HWY_INLINE void store_points(const PointLanes& v, Float4* out) {
  hn::StoreInterleaved4(v.x, v.y, v.z, v.w, DF(), &out->x);
}

// kf_point_map_normal(left, right, up, down) in each lane of `valid` (w of the points is not
// read): (n, 1) where it returns 1, zero where it returns 0 and outside `valid`.
HWY_INLINE PointLanes point_map_normals(MF valid, const PointLanes& l, const PointLanes& r,
                                        const PointLanes& u, const PointLanes& d) {
  const DF df;
  // dx = right - left, dy = down - up.
  const VF dxx = hn::Sub(r.x, l.x), dxy = hn::Sub(r.y, l.y), dxz = hn::Sub(r.z, l.z);
  const VF dyx = hn::Sub(d.x, u.x), dyy = hn::Sub(d.y, u.y), dyz = hn::Sub(d.z, u.z);
  // kf_cross3(dy, dx), kf_length3, kf_scale3(n, 1 / len).
  const VF nx = hn::Sub(hn::Mul(dyy, dxz), hn::Mul(dyz, dxy));
  const VF ny = hn::Sub(hn::Mul(dyz, dxx), hn::Mul(dyx, dxz));
  const VF nz = hn::Sub(hn::Mul(dyx, dxy), hn::Mul(dyy, dxx));
  const VF len = length3(Vec3{{nx, ny, nz}});
  valid = hn::And(valid, hn::Gt(len, hn::Zero(df)));  // !(len > 0) fails, NaN included
  const VF inv = hn::Div(hn::Set(df, 1.0f), len);
  return {hn::IfThenElseZero(valid, hn::Mul(nx, inv)), hn::IfThenElseZero(valid, hn::Mul(ny, inv)),
          hn::IfThenElseZero(valid, hn::Mul(nz, inv)),
          hn::IfThenElseZero(valid, hn::Set(df, 1.0f))};
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // KF_BACKEND_POINT_NORMALS_LANES_INL_H_
