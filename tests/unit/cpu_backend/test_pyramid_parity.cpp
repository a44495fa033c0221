// The depth and model pyramids (tracking/depth_pyramid.cpp) against their loops as first
// written: the same bits on real frames, also when the output buffers are reused, on every
// SIMD target this machine runs and the scalar reference form.
#include <gtest/gtest.h>

#include <random>

#include "fr1_frames.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/tracking/depth_pyramid.hpp"
#include "reference_pyramid.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

bool same_depth(const DepthImage& a, const DepthImage& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Each test once per target, the scalar reference included.
class PyramidParity : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};

TEST_P(PyramidParity, DepthPyramidMatchesTheFirstLoops) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  DepthPyramid pyramid;  // reused across frames, as the pipeline does
  for (std::size_t i = 0; i < 3; ++i) {
    build_depth_pyramid(f.depth[i], f.K, 5, pyramid);
    DepthImage depth = f.depth[i];
    PinholeIntrinsics K = f.K;
    for (int l = 0; l < 5; ++l) {
      if (l > 0) {
        depth = test::reference_downsample_depth(depth, 0.03f);
        K = K.downsampled(2);
      }
      EXPECT_TRUE(same_depth(pyramid.levels[l].depth_m, depth)) << "level " << l;
      EXPECT_EQ(test::differing_pixels(pyramid.levels[l].normals_C,
                                       test::reference_depth_normals(depth, K)),
                0)
          << "level " << l;
    }
  }
}

TEST_P(PyramidParity, ModelPyramidMatchesTheFirstLoop) {
  const test::Fr1Frames& f = test::fr1_frames();
  KF_REQUIRE_FR1(f);
  CpuMapBackend backend{MapConfig{}};
  const MapFrame frame{&f.depth[0], nullptr, f.K, f.T_W_C[0]};
  backend.allocate(frame);
  backend.integrate(frame);
  RaycastResult model;
  backend.raycast(f.K, f.T_W_C[0], RaycastSettings{}, model);
  Image<Float4> points, normals;
  Image<Float4> expected_points = model.points_W, expected_normals = model.normals_W;
  int valid = 0;
  for (int l = 1; l < 4; ++l) {
    downsample_with_holes(l == 1 ? model.points_W : Image<Float4>(points), false, points);
    downsample_with_holes(l == 1 ? model.normals_W : Image<Float4>(normals), true, normals);
    expected_points = test::reference_downsample_with_holes(expected_points, false);
    expected_normals = test::reference_downsample_with_holes(expected_normals, true);
    EXPECT_EQ(test::differing_pixels(points, expected_points), 0) << "level " << l;
    EXPECT_EQ(test::differing_pixels(normals, expected_normals), 0) << "level " << l;
    for (const Float4& p : points.pixels()) valid += p.w > 0;
  }
  EXPECT_GT(valid, 5000);
}

// Sizes around every lane count (the lanes, then the scalar rest of each row) on random depth
// with holes and depth jumps, and maps with holes.
TEST_P(PyramidParity, EverySizeMatchesTheFirstLoops) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.5f, 0.56f);
  std::uniform_int_distribution<int> kind(0, 9);
  PinholeIntrinsics K;
  K.fx = K.fy = 300.f;
  for (int w : {2, 3, 6, 9, 17, 34, 40, 66, 99})
    for (int h : {2, 3, 6}) {
      K.width = w;
      K.height = h;
      K.cx = 0.5f * w;
      K.cy = 0.5f * h;
      DepthImage d(w, h, 0.f);
      Image<Float4> map(w, h, Float4{});
      for (float& v : d.pixels()) {
        const int k = kind(rng);
        v = k == 0 ? 0.f : (k == 1 ? 2.0f : depth(rng));
      }
      for (Float4& p : map.pixels())
        if (kind(rng) != 0) p = Float4{depth(rng) - 0.5f, depth(rng), depth(rng), 1.f};
      DepthImage half;
      downsample_depth(d, half, 0.03f);
      EXPECT_TRUE(same_depth(half, test::reference_downsample_depth(d, 0.03f))) << w << "x" << h;
      EXPECT_EQ(test::differing_pixels(depth_normals(d, K), test::reference_depth_normals(d, K)), 0)
          << w << "x" << h;
      for (bool renormalize : {false, true})
        EXPECT_EQ(test::differing_pixels(downsample_with_holes(map, renormalize),
                                         test::reference_downsample_with_holes(map, renormalize)),
                  0)
            << w << "x" << h;
    }
}

INSTANTIATE_TEST_SUITE_P(Simd, PyramidParity, ::testing::ValuesIn(supported_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
