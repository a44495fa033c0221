// The batched ray march (cpu_ray_batch.hpp): lane code written once with Google Highway,
// compiled for every SIMD target and chosen at run time (core/simd_target.hpp), and the scalar
// march it must equal bit for bit.
#include "knobfusion/backend/cpu/cpu_ray_batch.hpp"

#include <algorithm>

#include "knobfusion/core/simd_target.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/cpu/cpu_ray_batch.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/cpu/cpu_ray_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kf::cpu::HWY_NAMESPACE {
namespace {

// Rays in flight: a ray's march is one long chain of dependent loads (read -> step -> next
// position -> read); 64 independent chains keep the core busy. On AVX-512 that is four groups
// of 16 lanes (two groups were 10-15 % slower, three 4 %, six no faster), and as many rays on
// narrower targets.
constexpr int kRaysInFlight = 64;
constexpr int kLaneGroups = std::max(4, kRaysInFlight / kMaxLanes);

// Lane values in memory, for the lanes that take a scalar path.
struct Spill {
  alignas(64) float f[3][kMaxLanes];
  explicit Spill(const Vec3& p) {
    for (int a = 0; a < 3; ++a) hn::Store(p.v[a], DF(), f[a]);
  }
};

// VoxelReader::interpolated at p for the lanes of `lanes` (b / ptr: a block and its pool
// index per lane, see interpolated_lanes); other lanes keep sdf.
VF interpolated(MF lanes, const Vec3& p, const VI b[3], VI ptr, const BlockLookup& lookup,
                const kf_voxel* voxels, VF sdf) {
  return hn::IfThenElse(lanes, interpolated_lanes(lanes, p, b, ptr, lookup, voxels), sdf);
}

// ray_finish for the lanes of `lanes`: writes out[pixel] = (p_W, 1).
void finish(MF lanes, Vec3 p, const Vec3& d, VF sdf, VI pixel, const BlockLookup& lookup,
            const kf_voxel* voxels, kf_map_params params, kf_ray_knobs knobs, Float4* out) {
  const DF df;
  const DI di;
  const VF mu = hn::Set(df, mu_in_voxels(params));
  p = advance(p, d, hn::Mul(sdf, mu));
  if (knobs.refine) {
    VI v[3], b[3];
    for (int a = 0; a < 3; ++a) {
      // The block of floor(p) (trilinear) or of floor(p + 0.5) (nearest).
      const VF at = knobs.interpolate ? p.v[a] : hn::Add(p.v[a], hn::Set(df, 0.5f));
      v[a] = floor_to_int(at);
      b[a] = block_of(v[a]);
    }
    const VI ptr = find_blocks(lanes, b, lookup);
    if (knobs.interpolate) {
      sdf = interpolated(lanes, p, b, ptr, lookup, voxels, sdf);
    } else {
      const MF found = hn::And(lanes, to_f(hn::Gt(ptr, hn::Set(di, -1))));
      sdf = gather_sdf(found, voxel_index(ptr, local_index(v)), voxels);
    }
    p = advance(p, d, hn::Mul(sdf, mu));
  }
  const VF voxel = hn::Set(df, params.voxel_size_m);
  for (VF& c : p.v) c = hn::Mul(c, voxel);
  const Spill p_W(p);
  alignas(64) int32_t where[kMaxLanes];
  hn::Store(pixel, di, where);
  for_each_lane(lanes, [&](int l) {
    out[where[l]] = Float4{p_W.f[0][l], p_W.f[1][l], p_W.f[2][l], 1.0f};
  });
}

// Rays that hit, waiting for ray_finish: done a vector at a time after the march (one at a
// time as they come, each would cost a whole vector pass).
struct Hits {
  std::vector<float> f[7];  // p x, y, z; dir x, y, z; sdf (voxel units)
  std::vector<int32_t> pixel;
  int count = 0;

  // Empties the list, with room for `rays` hits and a vector of slack (Compressor::store writes
  // a whole vector). The arrays keep their size between marches: allocating and
  // clearing them for every row of tiles made BM_Raycast 4 % slower.
  void reset(std::size_t rays) {
    if (pixel.size() < rays + kMaxLanes) {
      for (auto& v : f) v.resize(rays + kMaxLanes);
      pixel.resize(rays + kMaxLanes);
    }
    count = 0;
  }
  void add(MF lanes, const Vec3& p, const Vec3& d, VF sdf, VI where) {
    const DF df;
    const Compressor<> compress(lanes);
    for (int a = 0; a < 3; ++a) {
      compress.store(p.v[a], df, f[a].data() + count);
      compress.store(d.v[a], df, f[3 + a].data() + count);
    }
    compress.store(sdf, df, f[6].data() + count);
    count += static_cast<int>(compress.store(where, DI(), pixel.data() + count));
  }
};

// What every lane group of one march shares.
struct MarchShared {
  const RayQueue& queue;
  const BlockLookup& lookup;
  const kf_voxel* voxels;
  kf_map_params params;
  kf_ray_knobs knobs;
  Float4* out;
  Hits& hits;
  int next = 0;  // the next ray of the queue to start
};

// A vector of rays in flight, one per lane.
struct LaneGroup {
  Vec3 p, d;  // position and direction, voxel units
  VF t, len;  // distance marched and the march's length, voxel units
  // Per lane, the block of its last nearest read and its pool index (-1: not allocated); the
  // cache stays valid from one ray to the next.
  VI cached[3], ptr, pixel;
  VI v[3];  // the nearest voxel (look_up -> read_nearest)
  VF nearest_sdf;
  MF active, seen, found;  // seen: kf_cast_ray's seen_positive

  LaneGroup() {
    const DF df;
    const DI di;
    for (int a = 0; a < 3; ++a) {
      p.v[a] = d.v[a] = hn::Zero(df);
      cached[a] = hn::Set(di, 0x7fffffff);
      v[a] = hn::Zero(di);
    }
    t = len = nearest_sdf = hn::Zero(df);
    ptr = hn::Set(di, -1);
    pixel = hn::Zero(di);
    active = seen = found = no_lanes();
  }

  // Refills free lanes from the queue. Highway 1.0.3 has no expand-load: the active lanes are
  // compressed to the first lanes (a ray's results do not depend on its lane) and the next
  // rays of the queue loaded into the lanes behind them, in one unaligned load per array.
  // The block cache (cached, ptr) stays in its lanes: any block with its pool index is valid.
  void refill(MarchShared& m) {
    const DF df;
    const DI di;
    const int lanes = static_cast<int>(hn::Lanes(df));
    const int n = static_cast<int>(m.queue.size());
    const int kept = static_cast<int>(hn::CountTrue(df, active));
    if (kept == lanes || m.next >= n) return;
    const int take = std::min(lanes - kept, n - m.next);
    const MF first_kept = hn::FirstN(df, static_cast<std::size_t>(kept));
    if (kept != 0) {
      const Compressor<> compress(active);
      for (int a = 0; a < 3; ++a) {
        p.v[a] = compress(p.v[a]);
        d.v[a] = compress(d.v[a]);
      }
      t = compress(t);
      len = compress(len);
      pixel = compress(pixel);
      seen = hn::And(first_kept, hn::MaskFromVec(compress(hn::VecFromMask(df, seen))));
    }
    // Lane l >= kept takes ray next + l - kept: a load at next - kept (>= 0, each kept lane
    // holds a ray started before next); the lanes past the queue's end read its slack.
    const std::size_t at = static_cast<std::size_t>(m.next - kept);
    const MF fill = hn::AndNot(first_kept, hn::FirstN(df, static_cast<std::size_t>(kept + take)));
    const hn::Mask<DI> fill_i = to_i(fill);
    const RayQueue& q = m.queue;
    p.v[0] = hn::IfThenElse(fill, hn::LoadU(df, q.sx.data() + at), p.v[0]);
    p.v[1] = hn::IfThenElse(fill, hn::LoadU(df, q.sy.data() + at), p.v[1]);
    p.v[2] = hn::IfThenElse(fill, hn::LoadU(df, q.sz.data() + at), p.v[2]);
    d.v[0] = hn::IfThenElse(fill, hn::LoadU(df, q.dx.data() + at), d.v[0]);
    d.v[1] = hn::IfThenElse(fill, hn::LoadU(df, q.dy.data() + at), d.v[1]);
    d.v[2] = hn::IfThenElse(fill, hn::LoadU(df, q.dz.data() + at), d.v[2]);
    len = hn::IfThenElse(fill, hn::LoadU(df, q.length.data() + at), len);
    pixel = hn::IfThenElse(fill_i, hn::LoadU(di, q.pixel.data() + at), pixel);
    t = hn::IfThenZeroElse(fill, t);
    seen = hn::AndNot(fill, seen);
    active = hn::Or(first_kept, fill);
    m.next += take;
  }

  // One iteration of kf_cast_ray's loop in every active lane is look_up(), read_nearest() and
  // step(), called in that order. march_rays calls each phase for every group before the next
  // phase, so that the groups' gathers (block look-ups, then voxels) are in flight together
  // instead of one group's latency after the other's.

  // The nearest voxel of p (VoxelReader::nearest): its block, looked up where a lane moved.
  HWY_INLINE void look_up(MarchShared& m) {
    const VF half = hn::Set(DF(), 0.5f);
    VI b[3];
    MF moved = no_lanes();
    for (int a = 0; a < 3; ++a) {
      v[a] = floor_to_int(hn::Add(p.v[a], half));
      b[a] = block_of(v[a]);
      moved = hn::Or(moved, hn::And(active, hn::Not(to_f(hn::Eq(b[a], cached[a])))));
    }
    if (!hn::AllFalse(DF(), moved)) {
      const hn::Mask<DI> mi = to_i(moved);
      ptr = hn::IfThenElse(mi, find_blocks(moved, b, m.lookup), ptr);
      for (int a = 0; a < 3; ++a) cached[a] = hn::IfThenElse(mi, b[a], cached[a]);
    }
  }

  // Its sdf.
  HWY_INLINE void read_nearest(MarchShared& m) {
    found = hn::And(active, to_f(hn::Gt(ptr, hn::Set(DI(), -1))));
    nearest_sdf = gather_sdf(found, voxel_index(ptr, local_index(v)), m.voxels);
  }

  // The rest of the iteration (march_ray's loop body).
  HWY_INLINE void step(MarchShared& m) {
    const DF df;
    const VF half = hn::Set(df, 0.5f), zero = hn::Zero(df);
    VF sdf = nearest_sdf;
    // Lanes that finish this iteration (all active ones but those left waiting below).
    MF stepping = active;
    if (m.knobs.interpolate) {
      const MF near_surface =
          hn::And(found, hn::And(hn::Le(sdf, hn::Set(df, 0.1f)), hn::Ge(sdf, hn::Set(df, -0.5f))));
      if (!hn::AllFalse(df, near_surface)) {
        // Trilinear reads pay off in batches: lanes that need one wait (same position, so the
        // same read next time) until half the lanes do, or until no other lane can move on.
        const std::size_t batch = std::max<std::size_t>(1, hn::Lanes(df) / 2);
        if (hn::CountTrue(df, near_surface) >= batch ||
            hn::AllFalse(df, hn::Xor(near_surface, active)))
          sdf = interpolated(near_surface, p, cached, ptr, m.lookup, m.voxels, sdf);
        else
          stepping = hn::AndNot(near_surface, stepping);
      }
    }
    const MF solid = hn::And(stepping, hn::And(found, hn::Le(sdf, zero)));
    const MF hit = hn::And(solid, seen);
    seen = hn::Or(seen, hn::AndNot(solid, stepping));
    if (!hn::AllFalse(df, hit)) {
      m.hits.add(hit, p, d, sdf, pixel);
      active = hn::AndNot(hit, active);
      stepping = hn::AndNot(hit, stepping);
    }
    // Step: max(sdf * mu, 1) voxels in an allocated block, else to just past the block's face.
    VF step = lane_fmax(hn::Mul(sdf, hn::Set(df, mu_in_voxels(m.params))), hn::Set(df, 1.0f));
    const MF unallocated = hn::AndNot(found, stepping);
    if (!hn::AllFalse(df, unallocated)) {
      Vec3 q;
      for (int a = 0; a < 3; ++a) q.v[a] = hn::Add(p.v[a], half);
      step = hn::IfThenElse(unallocated, block_exit_distance(q, d), step);
    }
    const Vec3 moved_on = advance(p, d, step);
    for (int a = 0; a < 3; ++a) p.v[a] = hn::IfThenElse(stepping, moved_on.v[a], p.v[a]);
    t = hn::IfThenElse(stepping, hn::Add(t, step), t);
    const MF missed = hn::AndNot(hn::Lt(t, len), stepping);
    if (!hn::AllFalse(df, missed)) {
      alignas(64) int32_t where[kMaxLanes];
      hn::Store(pixel, DI(), where);
      for_each_lane(missed, [&](int l) { m.out[where[l]] = Float4{}; });
      active = hn::AndNot(missed, active);
    }
  }
};

}  // namespace

void MarchRaysLanes(const RayQueue& queue, const BlockLookup& lookup, const kf_voxel* voxels,
                    kf_map_params params, kf_ray_knobs knobs, Float4* out) {
  const DF df;
  const DI di;
  thread_local Hits hits;
  hits.reset(queue.size());
  MarchShared shared{queue, lookup, voxels, params, knobs, out, hits};
  // Each phase of an iteration for all groups before the next phase: while one group waits
  // for its gathers the others' are in flight.
  LaneGroup groups[kLaneGroups];
  while (true) {
    bool any = false;
    for (LaneGroup& g : groups) {
      g.refill(shared);
      any |= !hn::AllFalse(df, g.active);
    }
    if (!any) break;
    for (LaneGroup& g : groups)
      if (!hn::AllFalse(df, g.active)) g.look_up(shared);
    for (LaneGroup& g : groups)
      if (!hn::AllFalse(df, g.active)) g.read_nearest(shared);
    for (LaneGroup& g : groups)
      if (!hn::AllFalse(df, g.active)) g.step(shared);
  }
  const int lanes = static_cast<int>(hn::Lanes(df));
  for (int k = 0; k < hits.count; k += lanes) {
    const MF m = hn::FirstN(df, static_cast<std::size_t>(hits.count - k));
    Vec3 p, d;
    for (int a = 0; a < 3; ++a) {
      p.v[a] = hn::LoadU(df, hits.f[a].data() + k);
      d.v[a] = hn::LoadU(df, hits.f[3 + a].data() + k);
    }
    finish(m, p, d, hn::LoadU(df, hits.f[6].data() + k), hn::LoadU(di, hits.pixel.data() + k),
           lookup, voxels, params, knobs, out);
  }
}

}  // namespace kf::cpu::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace kf::cpu {

HWY_EXPORT(MarchRaysLanes);

void march_rays_scalar(const RayQueue& queue, VoxelReader& reader, kf_map_params params,
                       kf_ray_knobs knobs, Float4* out) {
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const Ray ray{kf_f3(queue.sx[i], queue.sy[i], queue.sz[i]),
                  kf_f3(queue.dx[i], queue.dy[i], queue.dz[i]), queue.length[i]};
    kf_float3 p_W;
    out[queue.pixel[i]] =
        march_ray(reader, params, knobs, ray, &p_W) ? Float4{p_W.x, p_W.y, p_W.z, 1.0f} : Float4{};
  }
}

void march_rays(const RayQueue& queue, VoxelReader& reader, const BlockLookup& lookup,
                const kf_voxel* voxels, kf_map_params params, kf_ray_knobs knobs, Float4* out) {
  if (simd_use_scalar())
    march_rays_scalar(queue, reader, params, knobs, out);
  else
    HWY_DYNAMIC_DISPATCH(MarchRaysLanes)(queue, lookup, voxels, params, knobs, out);
}

}  // namespace kf::cpu
#endif  // HWY_ONCE
