#include "knobfusion/backend/cpu/cpu_ray_batch.hpp"

#include <algorithm>

#if defined(__AVX512F__) && defined(__BMI2__)
#define KF_RAY_BATCH_AVX512 1
// GCC 12's _mm512_undefined_* initialise a variable from itself, which -Wuninitialized
// reports wherever those intrinsics are inlined (a known false positive).
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "knobfusion/backend/cpu/cpu_ray_lanes_avx512.hpp"
#endif

namespace kf::cpu {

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

#if KF_RAY_BATCH_AVX512

bool batched_march_available() {
  return true;
}

namespace {

using avx512::Mask;
using avx512::Vec3;

constexpr int kLaneGroups = 4;
constexpr int kInterpolationBatch = 8;

template <class Fn>
void for_each_lane(Mask m, Fn&& fn) {
  for (unsigned bits = m; bits != 0; bits &= bits - 1) fn(__builtin_ctz(bits));
}

// Lane values in memory, for the lanes that take a scalar path.
struct Spill {
  alignas(64) float f[3][16];
  explicit Spill(const Vec3& p) {
    for (int a = 0; a < 3; ++a) _mm512_store_ps(f[a], p.v[a]);
  }
  kf_float3 at(int l) const { return kf_f3(f[0][l], f[1][l], f[2][l]); }
};

// VoxelReader::interpolated at p for the lanes of `lanes` (b / ptr: a block and its pool index
// per lane, see avx512::interpolated_lanes).
__m512 interpolated(Mask lanes, const Vec3& p, const __m512i b[3], __m512i ptr,
                    const BlockLookup& lookup, const kf_voxel* voxels, __m512 sdf) {
  return _mm512_mask_mov_ps(sdf, lanes,
                            avx512::interpolated_lanes(lanes, p, b, ptr, lookup, voxels));
}

// ray_finish for the lanes of `lanes`: writes out[pixel] = (p_W, 1).
void finish(Mask lanes, Vec3 p, const Vec3& d, __m512 sdf, __m512i pixel, const BlockLookup& lookup,
            const kf_voxel* voxels, kf_map_params params, kf_ray_knobs knobs, VoxelReader& reader,
            Float4* out) {
  const __m512 mu = _mm512_set1_ps(mu_in_voxels(params));
  p = avx512::advance(p, d, _mm512_mul_ps(sdf, mu));
  if (knobs.refine) {
    __m512i v[3], b[3];
    for (int a = 0; a < 3; ++a) {
      // The block of floor(p) (trilinear) or of floor(p + 0.5) (nearest).
      const __m512 at = knobs.interpolate ? p.v[a] : _mm512_add_ps(p.v[a], _mm512_set1_ps(0.5f));
      v[a] = _mm512_cvttps_epi32(avx512::floor_ps(at));
      b[a] = _mm512_srai_epi32(v[a], 3);
    }
    const __m512i ptr = avx512::find_blocks(lanes, b, lookup);
    if (knobs.interpolate) {
      sdf = interpolated(lanes, p, b, ptr, lookup, voxels, sdf);
    } else {
      const Mask found = lanes & _mm512_cmpge_epi32_mask(ptr, _mm512_setzero_si512());
      sdf = avx512::gather_sdf(found, avx512::voxel_index(ptr, avx512::local_index(v)), voxels);
    }
    p = avx512::advance(p, d, _mm512_mul_ps(sdf, mu));
  }
  const __m512 voxel = _mm512_set1_ps(params.voxel_size_m);
  for (__m512& c : p.v) c = _mm512_mul_ps(c, voxel);
  const Spill p_W(p);
  alignas(64) int where[16];
  _mm512_store_si512(where, pixel);
  for_each_lane(lanes, [&](int l) {
    out[where[l]] = Float4{p_W.f[0][l], p_W.f[1][l], p_W.f[2][l], 1.0f};
  });
}

// Rays that hit, waiting for ray_finish: done 16 at a time after the march (one at a time as
// they come, each would cost a whole vector pass).
struct Hits {
  std::vector<float> f[7];  // p x, y, z; dir x, y, z; sdf
  std::vector<int> pixel;
  int count = 0;

  // Empties the list, with room for `rays` hits and a lane set of slack (the arrays keep
  // their size between marches: allocating and clearing them for every row of tiles made
  // BM_Raycast 4 % slower, 5.32 against 5.12 ms on one thread).
  void reset(std::size_t rays) {
    if (pixel.size() < rays + 16) {
      for (auto& v : f) v.resize(rays + 16);
      pixel.resize(rays + 16);
    }
    count = 0;
  }
  void add(Mask lanes, const Vec3& p, const Vec3& d, __m512 sdf, __m512i where) {
    for (int a = 0; a < 3; ++a) {
      _mm512_mask_compressstoreu_ps(f[a].data() + count, lanes, p.v[a]);
      _mm512_mask_compressstoreu_ps(f[3 + a].data() + count, lanes, d.v[a]);
    }
    _mm512_mask_compressstoreu_ps(f[6].data() + count, lanes, sdf);
    _mm512_mask_compressstoreu_epi32(pixel.data() + count, lanes, where);
    count += __builtin_popcount(lanes);
  }
};

// What every lane group of one march shares.
struct MarchShared {
  const RayQueue& queue;
  VoxelReader& reader;
  const BlockLookup& lookup;
  const kf_voxel* voxels;
  kf_map_params params;
  kf_ray_knobs knobs;
  Float4* out;
  Hits& hits;
  int next = 0;  // the next ray of the queue to start
};

// 16 rays in flight, one per lane.
struct LaneGroup {
  Vec3 p{{_mm512_setzero_ps(), _mm512_setzero_ps(), _mm512_setzero_ps()}};
  Vec3 d = p;
  __m512 t = _mm512_setzero_ps(), len = _mm512_setzero_ps();
  // Per lane, the block of its last nearest read and its pool index (-1: not allocated); the
  // cache stays valid from one ray to the next.
  __m512i cached[3] = {_mm512_set1_epi32(0x7fffffff), _mm512_set1_epi32(0x7fffffff),
                       _mm512_set1_epi32(0x7fffffff)};
  __m512i ptr = _mm512_set1_epi32(-1), pixel = _mm512_setzero_si512();
  Mask active = 0, seen = 0;  // seen: kf_cast_ray's seen_positive

  // Refills free lanes from the queue (expand-load: consecutive rays into the free lanes).
  void refill(MarchShared& m) {
    const Mask free_lanes = static_cast<Mask>(~active);
    const int n = static_cast<int>(m.queue.size());
    if (free_lanes == 0 || m.next >= n) return;
    const int room = __builtin_popcount(free_lanes), take = std::min(room, n - m.next);
    const Mask fill =
        take == room ? free_lanes : static_cast<Mask>(_pdep_u32((1u << take) - 1, free_lanes));
    const RayQueue& q = m.queue;
    const float* from[6] = {q.sx.data(), q.sy.data(), q.sz.data(),
                            q.dx.data(), q.dy.data(), q.dz.data()};
    for (int a = 0; a < 3; ++a) {
      p.v[a] = _mm512_mask_expandloadu_ps(p.v[a], fill, from[a] + m.next);
      d.v[a] = _mm512_mask_expandloadu_ps(d.v[a], fill, from[3 + a] + m.next);
    }
    len = _mm512_mask_expandloadu_ps(len, fill, q.length.data() + m.next);
    pixel = _mm512_mask_expandloadu_epi32(pixel, fill, q.pixel.data() + m.next);
    t = _mm512_mask_mov_ps(t, fill, _mm512_setzero_ps());
    seen = static_cast<Mask>(seen & ~fill);
    active = static_cast<Mask>(active | fill);
    m.next += take;
  }

  // One iteration of kf_cast_ray's loop in every active lane is look_up(), read_nearest() and
  // step(), called in that order. march_rays calls each phase for every group before the next
  // phase, so that the groups' gathers (block look-ups, then voxels) are in flight together
  // instead of one group's latency after the other's.

  // The nearest voxel of p (VoxelReader::nearest): its block, looked up where a lane moved.
  __m512i v[3];
  __attribute__((always_inline)) void look_up(MarchShared& m) {
    const __m512 half = _mm512_set1_ps(0.5f);
    __m512i b[3];
    Mask moved = 0;
    for (int a = 0; a < 3; ++a) {
      v[a] = _mm512_cvttps_epi32(avx512::floor_ps(_mm512_add_ps(p.v[a], half)));
      b[a] = _mm512_srai_epi32(v[a], 3);
      moved |= _mm512_mask_cmpneq_epi32_mask(active, b[a], cached[a]);
    }
    if (moved != 0) {
      ptr = _mm512_mask_mov_epi32(ptr, moved, avx512::find_blocks(moved, b, m.lookup));
      for (int a = 0; a < 3; ++a) cached[a] = _mm512_mask_mov_epi32(cached[a], moved, b[a]);
    }
  }

  // Its sdf.
  Mask found = 0;
  __m512 nearest_sdf = _mm512_setzero_ps();
  __attribute__((always_inline)) void read_nearest(MarchShared& m) {
    found = _mm512_mask_cmpge_epi32_mask(active, ptr, _mm512_setzero_si512());
    nearest_sdf =
        avx512::gather_sdf(found, avx512::voxel_index(ptr, avx512::local_index(v)), m.voxels);
  }

  // The rest of the iteration.
  __attribute__((always_inline)) void step(MarchShared& m) {
    const __m512 half = _mm512_set1_ps(0.5f), zero = _mm512_setzero_ps();
    __m512 sdf = nearest_sdf;
    // Lanes that finish this iteration (all active ones but those left waiting below).
    Mask stepping = active;
    if (m.knobs.interpolate) {
      const Mask near_surface = found & _mm512_cmp_ps_mask(sdf, _mm512_set1_ps(0.1f), _CMP_LE_OQ) &
                                _mm512_cmp_ps_mask(sdf, _mm512_set1_ps(-0.5f), _CMP_GE_OQ);
      if (near_surface != 0) {
        // Trilinear reads pay off in batches: lanes that need one wait (same position, so the
        // same read next time) until enough do, or until no other lane can move on.
        if (__builtin_popcount(near_surface) >= kInterpolationBatch || near_surface == active)
          sdf = interpolated(near_surface, p, cached, ptr, m.lookup, m.voxels, sdf);
        else
          stepping = static_cast<Mask>(stepping & ~near_surface);
      }
    }
    const Mask solid = stepping & found & _mm512_cmp_ps_mask(sdf, zero, _CMP_LE_OQ);
    const Mask hit = solid & seen;
    seen = static_cast<Mask>(seen | (stepping & ~solid));
    if (hit != 0) {
      m.hits.add(hit, p, d, sdf, pixel);
      active = static_cast<Mask>(active & ~hit);
      stepping = static_cast<Mask>(stepping & ~hit);
    }
    // Step: max(sdf * mu, 1) voxels in an allocated block, else to just past the block's face.
    __m512 step = avx512::lane_fmax(_mm512_mul_ps(sdf, _mm512_set1_ps(mu_in_voxels(m.params))),
                                    _mm512_set1_ps(1.0f));
    const Mask unallocated = stepping & ~found;
    if (unallocated != 0) {
      Vec3 q;
      for (int a = 0; a < 3; ++a) q.v[a] = _mm512_add_ps(p.v[a], half);
      step = _mm512_mask_mov_ps(step, unallocated, avx512::block_exit_distance(q, d));
    }
    const Vec3 moved_on = avx512::advance(p, d, step);
    for (int a = 0; a < 3; ++a) p.v[a] = _mm512_mask_mov_ps(p.v[a], stepping, moved_on.v[a]);
    t = _mm512_mask_add_ps(t, stepping, t, step);
    const Mask missed = stepping & ~_mm512_cmp_ps_mask(t, len, _CMP_LT_OQ);
    if (missed != 0) {
      alignas(64) int where[16];
      _mm512_store_si512(where, pixel);
      for_each_lane(missed, [&](int l) { m.out[where[l]] = Float4{}; });
      active = static_cast<Mask>(active & ~missed);
    }
  }
};

}  // namespace

void march_rays(const RayQueue& queue, VoxelReader& reader, const BlockLookup& lookup,
                const kf_voxel* voxels, kf_map_params params, kf_ray_knobs knobs, Float4* out) {
  thread_local Hits hits;
  hits.reset(queue.size());
  MarchShared shared{queue, reader, lookup, voxels, params, knobs, out, hits};
  // Four groups, each phase of an iteration for all of them before the next phase: a ray's
  // march is a chain of dependent loads, and while one group waits for its gathers the
  // others' are in flight (two groups stepped one after the other, as before, were 10-15 %
  // slower; with the block grid, two phased groups 10 % and three 4 % slower than four, six
  // no faster).
  LaneGroup groups[kLaneGroups];
  while (true) {
    bool any = false;
    for (LaneGroup& g : groups) {
      g.refill(shared);
      any |= g.active != 0;
    }
    if (!any) break;
    for (LaneGroup& g : groups)
      if (g.active != 0) g.look_up(shared);
    for (LaneGroup& g : groups)
      if (g.active != 0) g.read_nearest(shared);
    for (LaneGroup& g : groups)
      if (g.active != 0) g.step(shared);
  }
  for (int k = 0; k < hits.count; k += 16) {
    const Mask lanes = hits.count - k >= 16 ? Mask(0xffff) : Mask((1u << (hits.count - k)) - 1);
    Vec3 p, d;
    for (int a = 0; a < 3; ++a) {
      p.v[a] = _mm512_loadu_ps(hits.f[a].data() + k);
      d.v[a] = _mm512_loadu_ps(hits.f[3 + a].data() + k);
    }
    finish(lanes, p, d, _mm512_loadu_ps(hits.f[6].data() + k),
           _mm512_loadu_si512(hits.pixel.data() + k), lookup, voxels, params, knobs, reader, out);
  }
}

#else  // no AVX-512: the scalar march

bool batched_march_available() {
  return false;
}

void march_rays(const RayQueue& queue, VoxelReader& reader, const BlockLookup&, const kf_voxel*,
                kf_map_params params, kf_ray_knobs knobs, Float4* out) {
  march_rays_scalar(queue, reader, params, knobs, out);
}

#endif

}  // namespace kf::cpu
