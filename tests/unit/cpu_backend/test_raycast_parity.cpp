// The optimised ray march (backend/cpu/cpu_ray_march.hpp, and the lane march of
// cpu_ray_batch.hpp on every SIMD target this machine runs) against shared/raycast.h's
// kf_cast_ray on the map's own table: every pixel's bits must agree, for every knob.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "analytic_depth.hpp"
#include "fr1_frames.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/backend/cpu/cpu_ray_batch.hpp"
#include "knobfusion/backend/shared_conversions.hpp"
#include "reference_loops.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

using test::differing_pixels;

// Each test once per SIMD target: the lane march and lane ray set-up of each lane target, and
// the scalar target's march_rays_scalar / queue_rays_scalar (the reference the lanes equal).
class RaycastParity : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};
// The lane ray set-up of each lane target against queue_rays_scalar.
class RaySetup : public RaycastParity {};

// A backend with the fr1/xyz fixture frames fused (reference fusion, so that this test does not
// depend on the optimised fusion).
CpuMapBackend& fr1_map() {
  static CpuMapBackend backend{MapConfig{}};
  static bool built = false;
  const test::Fr1Frames& f = test::fr1_frames();
  if (!built) {
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      const MapFrame frame{&f.depth[i], nullptr, f.K, f.T_W_C[i]};
      backend.allocate(frame);
      test::reference_integrate(backend.map(), backend.allocator().visible_slots(), frame);
    }
    built = true;
  }
  return backend;
}

std::vector<RaycastSettings> all_knobs() {
  std::vector<RaycastSettings> out;
  for (int minmax : {0, 1, 2})
    for (bool interpolate : {false, true})
      for (bool refine : {false, true}) {
        RaycastSettings s;
        s.interpolate = interpolate;
        s.refine = refine;
        s.minmax = minmax;
        out.push_back(s);
      }
  return out;
}

void expect_same_as_reference(CpuMapBackend& backend, const PinholeIntrinsics& K, const Pose& T_W_C,
                              const RaycastSettings& s, int min_hits) {
  RaycastResult result;
  backend.raycast(K, T_W_C, s, result);
  const Image<Float4> expected =
      test::reference_cast_rays(backend.map(), backend.last_range_image(), K, T_W_C, s);
  int hits = 0;
  for (const Float4& p : expected.pixels()) hits += p.w > 0;
  EXPECT_GE(hits, min_hits);  // the comparison means something
  EXPECT_EQ(differing_pixels(result.points_W, expected), 0)
      << "interpolate " << s.interpolate << " refine " << s.refine << " minmax " << s.minmax;
  EXPECT_EQ(differing_pixels(result.normals_W, test::reference_normals(expected)), 0);
}

TEST_P(RaycastParity, Fr1EveryKnobMatchesKfCastRay) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  CpuMapBackend& backend = fr1_map();
  const std::size_t i = f.depth.size() / 2;
  backend.allocate({&f.depth[i], nullptr, f.K, f.T_W_C[i]});
  for (const RaycastSettings& s : all_knobs())
    expect_same_as_reference(backend, f.K, f.T_W_C[i], s, f.K.width * f.K.height / 2);
}

TEST_P(RaycastParity, Fr1DefaultKnobsOverSeveralViews) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  CpuMapBackend& backend = fr1_map();
  for (std::size_t i : {std::size_t{0}, f.depth.size() - 1}) {
    backend.allocate({&f.depth[i], nullptr, f.K, f.T_W_C[i]});
    expect_same_as_reference(backend, f.K, f.T_W_C[i], RaycastSettings{}, 20000);
  }
  // A view no frame was taken from, with the visible list of that view only.
  Pose T = f.T_W_C[0];
  T.translation() += Eigen::Vector3d(0.05, -0.03, 0.1);
  backend.allocator().find_visible(backend.map(), f.K, T);
  expect_same_as_reference(backend, f.K, T, RaycastSettings{}, 20000);
}

// The analytic scene, seen from three poses, with its view's visible list.
struct SyntheticMap {
  CpuMapBackend backend;
  PinholeIntrinsics K = test::test_intrinsics();
  Pose view = Pose::Identity();

  static MapConfig small_config() {
    MapConfig c;
    c.num_buckets = 0x10000;
    c.excess_size = 0x4000;
    c.num_blocks = 0x4000;
    return c;
  }
  SyntheticMap() : backend(small_config()) {
    test::SphereAndWall scene;
    scene.centre_W = Eigen::Vector3d(-0.05, -0.04, 0.0);
    scene.wall_z_W = 0.6;
    for (int i = 0; i < 3; ++i) {
      Pose T = Pose::Identity();
      T.translation() = Eigen::Vector3d(-0.03 * i, 0.02 * i, -1.0);
      const DepthImage depth = scene.render(K, T);
      const MapFrame frame{&depth, nullptr, K, T};
      backend.allocate(frame);
      test::reference_integrate(backend.map(), backend.allocator().visible_slots(), frame);
    }
    view.translation() = Eigen::Vector3d(-0.02, 0.01, -1.0);
    view.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
    backend.allocator().find_visible(backend.map(), K, view);
  }
};

// The analytic scene puts blocks at negative coordinates on every axis (shift and mask must
// agree with floor division there), and the wall far behind the sphere gives long marches.
TEST_P(RaycastParity, SyntheticSceneAroundTheOrigin) {
  SyntheticMap m;
  for (const RaycastSettings& s : all_knobs())
    expect_same_as_reference(m.backend, m.K, m.view, s, m.K.width * m.K.height / 2);
}

// With one block far away, the blocks span a box too large for CpuBlockIndex's grid: the march
// then looks blocks up in the hash table, and must return the same bits.
TEST_P(RaycastParity, SyntheticSceneWithoutTheBlockGrid) {
  SyntheticMap m;
  int slot;
  ASSERT_EQ(m.backend.map().find_or_insert(Eigen::Vector3i(20000, 0, -20000), &slot),
            InsertResult::kAllocated);
  CpuBlockIndex index;
  index.rebuild(m.backend.map());
  ASSERT_EQ(index.grid().cells, nullptr);
  RangeImage range;
  build_range_image(m.backend.map(), m.backend.allocator().visible_slots(), m.K, m.view, 0.05f,
                    range);
  for (const RaycastSettings& s : all_knobs()) {
    RaycastResult result;
    cpu_cast_rays(m.backend.map(), index, range, m.K, m.view, s, result);
    const Image<Float4> expected =
        test::reference_cast_rays(m.backend.map(), range, m.K, m.view, s);
    int hits = 0;
    for (const Float4& p : expected.pixels()) hits += p.w > 0;
    EXPECT_GE(hits, m.K.width * m.K.height / 2);
    EXPECT_EQ(differing_pixels(result.points_W, expected), 0)
        << "interpolate " << s.interpolate << " refine " << s.refine << " minmax " << s.minmax;
  }
}

// The vector ray set-up queues the same rays, in the same order, as the scalar one, for
// rectangles of every shape (the lanes' pixel coordinates are computed in float).
TEST_P(RaySetup, VectorQueueEqualsScalarQueueForEveryRectangle) {
  const kf_map_params params = TsdfMap(SyntheticMap::small_config()).params();
  const PinholeIntrinsics K = test::test_intrinsics();
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  const kf_pose Tk = to_kf_pose(T);
  const kf_intrinsics Kk = to_kf_intrinsics(K);
  const int rects[][4] = {{0, 1, 0, 1},   {5, 8, 2, 9},   {8, 16, 8, 16},  {3, 20, 7, 12},
                          {0, 160, 0, 1}, {0, 1, 0, 120}, {0, 160, 0, 120}};
  for (const auto& r : rects) {
    cpu::RayQueue vector_queue, scalar_queue;
    vector_queue.reset(K.width * K.height);
    scalar_queue.reset(K.width * K.height);
    std::vector<Float4> out_v(K.width * K.height, Float4{1, 1, 1, 1}), out_s = out_v;
    cpu::queue_rays(vector_queue, params, Tk, Kk, r[0], r[1], r[2], r[3], 0.2f, 3.0f, out_v.data());
    cpu::queue_rays_scalar(scalar_queue, params, Tk, Kk, r[0], r[1], r[2], r[3], 0.2f, 3.0f,
                           out_s.data());
    ASSERT_EQ(vector_queue.count, (r[1] - r[0]) * (r[3] - r[2]));
    ASSERT_EQ(vector_queue.count, scalar_queue.count);
    for (int i = 0; i < scalar_queue.count; ++i) {
      ASSERT_EQ(vector_queue.pixel[i], scalar_queue.pixel[i]) << i;
      using Field = std::vector<float> cpu::RayQueue::*;
      for (Field field :
           {&cpu::RayQueue::sx, &cpu::RayQueue::sy, &cpu::RayQueue::sz, &cpu::RayQueue::dx,
            &cpu::RayQueue::dy, &cpu::RayQueue::dz, &cpu::RayQueue::length}) {
        const float a = (vector_queue.*field)[i], b = (scalar_queue.*field)[i];
        ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << i;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, RaycastParity, ::testing::ValuesIn(supported_simd_targets()),
                         test::SimdTargetParamName);
INSTANTIATE_TEST_SUITE_P(Simd, RaySetup, ::testing::ValuesIn(test::lane_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
