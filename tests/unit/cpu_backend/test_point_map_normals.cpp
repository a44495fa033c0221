// compute_point_map_normals (Highway lanes and the scalar rest, on every SIMD target this
// machine runs, and the scalar reference form) against the plain loop over shared/raycast.h's
// kf_point_map_normal: the same bits at every pixel, for every image size.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fr1_frames.hpp"
#include "knobfusion/backend/point_map_normals.hpp"
#include "reference_loops.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

// A bumpy surface seen head-on, with holes (w = 0), a flat patch of one repeated point (the
// normal is undefined there) and points at the same place as their neighbours.
Image<Float4> bumpy_points(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-0.002f, 0.002f);
  std::uniform_int_distribution<int> hole(0, 9);
  Image<Float4> points(w, h, Float4{});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (hole(rng) == 0) continue;
      const float z = 1.0f + 0.05f * std::sin(0.3f * x) * std::cos(0.2f * y) + noise(rng);
      points.at(x, y) = Float4{0.004f * x, 0.004f * y, z, 1.0f};
      if (x > w / 2 && y < h / 3) points.at(x, y) = Float4{0.5f, 0.5f, 1.0f, 1.0f};
    }
  return points;
}

// Each test once per target, the scalar reference included.
class PointMapNormals : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};

TEST_P(PointMapNormals, SameBitsAsTheSharedFunctionForEverySize) {
  int defined = 0;
  for (int w : {1, 2, 3, 4, 16, 17, 18, 19, 33, 160, 321})
    for (int h : {1, 2, 3, 5, 9}) {
      RaycastResult result;
      result.points_W = bumpy_points(w, h, static_cast<unsigned>(w * 31 + h));
      compute_point_map_normals(result);
      const Image<Float4> expected = test::reference_normals(result.points_W);
      EXPECT_EQ(test::differing_pixels(result.normals_W, expected), 0) << w << " x " << h;
      for (const Float4& n : expected.pixels()) defined += n.w > 0;
    }
  EXPECT_GT(defined, 1000);  // the comparison covers real normals, not only zeros
}

TEST_P(PointMapNormals, AReusedBufferIsOverwrittenEverywhere) {
  RaycastResult result;
  result.points_W = bumpy_points(64, 8, 1);
  result.normals_W = Image<Float4>(64, 8, Float4{7.0f, 7.0f, 7.0f, 7.0f});  // stale values
  compute_point_map_normals(result);
  EXPECT_EQ(test::differing_pixels(result.normals_W, test::reference_normals(result.points_W)), 0);
}

INSTANTIATE_TEST_SUITE_P(Simd, PointMapNormals, ::testing::ValuesIn(supported_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
