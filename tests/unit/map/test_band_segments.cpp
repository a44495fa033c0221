// The allocation's band segments: every SIMD target's row lanes against the scalar
// band_segment, bit for bit, and the segment against its definition in metres.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "knobfusion/map/band_segments.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

BandGeometry tilted_pose() {
  // A rotation about (1, 2, 3) by 0.7 rad (Rodrigues), and a translation.
  const double axis[3] = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)};
  const double c = std::cos(0.7), s = std::sin(0.7);
  BandGeometry g;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double r = (1 - c) * axis[i] * axis[j] + (i == j ? c : 0.0);
      const int k = 3 - i - j;  // the third axis when i != j
      if (i != j) r += ((j == (i + 1) % 3) ? -1.0 : 1.0) * s * axis[k];
      g.R_W_C[3 * i + j] = static_cast<float>(r);
    }
  g.t_W_C[0] = 0.31f;
  g.t_W_C[1] = -1.27f;
  g.t_W_C[2] = 2.05f;
  g.mu_m = 0.02f;
  g.inv_block_m = 1.0f / 0.08f;
  return g;
}

TEST(BandSegment, EndsLieMuEitherSideOfThePointAlongItsRay) {
  const BandGeometry g = tilted_pose();
  const float p_C[3] = {0.3f, -0.2f, 1.5f};
  float a[3], b[3];
  band_segment(g, p_C, a, b);
  const double len = std::sqrt(0.3 * 0.3 + 0.2 * 0.2 + 1.5 * 1.5);
  for (int i = 0; i < 3; ++i) {
    double lo = 0, hi = 0;
    for (int j = 0; j < 3; ++j) {
      lo += g.R_W_C[3 * i + j] * p_C[j] * (1 - 0.02 / len);
      hi += g.R_W_C[3 * i + j] * p_C[j] * (1 + 0.02 / len);
    }
    EXPECT_NEAR(a[i], (lo + g.t_W_C[i]) / 0.08, 1e-5) << "axis " << i;
    EXPECT_NEAR(b[i], (hi + g.t_W_C[i]) / 0.08, 1e-5) << "axis " << i;
  }
}

class BandSegmentsRow : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};

TEST_P(BandSegmentsRow, EqualsTheScalarSegmentOfEveryPixelWithAReading) {
  const BandGeometry g = tilted_pose();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.3f, 6.0f), unit(0.f, 1.f);
  // Widths that leave partial vectors on every target; holes, NaN and negative readings.
  for (int width : {1, 5, 19, 64, 321}) {
    std::vector<float> ray_x(static_cast<std::size_t>(width)), d(ray_x.size());
    for (int x = 0; x < width; ++x) {
      ray_x[x] = (static_cast<float>(x) - 0.5f * width) / 525.f;
      const float u = unit(rng);
      d[x] = u < 0.2f ? 0.f : u < 0.25f ? NAN : u < 0.3f ? -1.f : depth(rng);
    }
    const float ray_y = -0.31f;
    BandRow row;
    band_segments_row(g, ray_x.data(), ray_y, d.data(), width, row);
    int k = 0;
    for (int x = 0; x < width; ++x) {
      if (!(d[x] > 0.f)) continue;
      ASSERT_LT(k, row.count) << "width " << width;
      const float p_C[3] = {ray_x[x] * d[x], ray_y * d[x], d[x]};
      float a[3], b[3];
      band_segment(g, p_C, a, b);
      bool single = true;
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(std::memcmp(&a[i], &row.a[i][k], sizeof(float)), 0) << "x " << x;
        EXPECT_EQ(std::memcmp(&b[i], &row.b[i][k], sizeof(float)), 0) << "x " << x;
        EXPECT_EQ(row.cell[i][k], static_cast<int>(std::floor(a[i]))) << "x " << x;
        single = single && std::floor(a[i]) == std::floor(b[i]);
      }
      EXPECT_EQ(row.single[k] != 0, single) << "x " << x;
      ++k;
    }
    EXPECT_EQ(k, row.count) << "width " << width;
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, BandSegmentsRow, ::testing::ValuesIn(supported_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
