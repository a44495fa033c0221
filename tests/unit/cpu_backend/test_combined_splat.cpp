// The CPU backend's row-vectorised footprint splat against shared/combined.h's
// kf_combined_splat_depth, pixel by pixel, to the bit.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/shared/combined.h"

namespace kf {
namespace {

// Sparse selected depths: two surfaces (one 3-6 cm behind the other, so the front-most rule
// matters), holes, and image borders.
Image<float> sparse_depths(int width, int height, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Image<float> z(width, height, 0.f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (u(rng) > density) continue;
      const float front = 0.45f + 0.002f * static_cast<float>(x % 50) + 0.001f * u(rng);
      z.at(x, y) = (x / 40 + y / 30) % 2 ? front : front + 0.03f + 0.03f * u(rng);
    }
  return z;
}

TEST(CombinedSplat, RowLoopsMatchTheSharedFunctionBitForBit) {
  const int width = 97, height = 61;  // odd sizes: no row is a whole number of vectors
  for (int radius : {1, 3, 5})
    for (double density : {0.05, 0.3, 0.9}) {
      const Image<float> z = sparse_depths(width, height, density, 7u + radius);
      Image<float> fast;
      cpu_splat_depths(z, 258.f, 0.01f, 0.02f, radius, fast);
      Image<float> r(width, height, 0.f);
      for (std::size_t i = 0; i < z.size(); ++i)
        if (z[i] > 0.f) r[i] = kf_combined_splat_radius(z[i], 258.f, 0.01f, radius);
      long covered = 0, differing = 0;
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
          const float expected =
              kf_combined_splat_depth(z.data(), r.data(), width, height, x, y, 0.02f, radius);
          const float got = fast.at(x, y);
          differing += std::memcmp(&expected, &got, sizeof(float)) != 0;
          covered += expected > 0.f;
        }
      EXPECT_EQ(differing, 0) << "radius " << radius << " density " << density;
      EXPECT_GT(covered, width * height * density) << "splats cover more than their own pixels";
    }
}

TEST(CombinedSplat, KeepsTheFrontSurfaceAndItsOwnRadius) {
  Image<float> z(9, 9, 0.f);
  z.at(4, 4) = 0.5f;  // reach 0.75 * 258 * 0.01 / 0.5 = 3.87 px, capped at radius 2
  z.at(6, 4) = 0.6f;  // 10 cm behind: not the front surface where both cover
  Image<float> out;
  cpu_splat_depths(z, 258.f, 0.01f, 0.02f, 2, out);
  EXPECT_FLOAT_EQ(out.at(4, 4), 0.5f);
  EXPECT_FLOAT_EQ(out.at(5, 4), 0.5f);  // covered by both: the front one wins
  EXPECT_FLOAT_EQ(out.at(8, 4), 0.6f);  // only the back one reaches
  EXPECT_EQ(out.at(0, 0), 0.f);         // out of both footprints
  EXPECT_FLOAT_EQ(out.at(2, 2), 0.5f);  // Chebyshev distance 2
}

}  // namespace
}  // namespace kf
