#include <gtest/gtest.h>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/timer.hpp"

namespace kf {
namespace {

TEST(Camera, DownsampleKeepsPixelCentres) {
  const PinholeIntrinsics K{640, 480, 525.f, 525.f, 319.5f, 239.5f};
  const PinholeIntrinsics H = K.downsampled(2);
  EXPECT_EQ(H.width, 320);
  EXPECT_EQ(H.height, 240);
  EXPECT_FLOAT_EQ(H.fx, 262.5f);
  // The centre of the 640-wide image (319.5) is the centre of the 320-wide one (159.5).
  EXPECT_FLOAT_EQ(H.cx, 159.5f);
  EXPECT_FLOAT_EQ(H.cy, 119.5f);
}

TEST(Camera, ProjectBackprojectRoundTrip) {
  const PinholeIntrinsics K{320, 240, 262.5f, 261.f, 160.f, 120.f};
  const Eigen::Vector3f p = K.backproject(12.25f, 200.5f, 1.7f);
  const Eigen::Vector2f uv = K.project(p);
  EXPECT_NEAR(uv.x(), 12.25f, 1e-4);
  EXPECT_NEAR(uv.y(), 200.5f, 1e-4);
}

TEST(Timer, SummaryMedianAndP95) {
  std::vector<double> samples;
  for (int i = 1; i <= 100; ++i) samples.push_back(i);
  const TimingSummary s = summarize(samples);
  EXPECT_EQ(s.count, 100u);
  EXPECT_DOUBLE_EQ(s.median_ms, 50.5);
  EXPECT_NEAR(s.p95_ms, 95.05, 1e-9);
  EXPECT_DOUBLE_EQ(s.min_ms, 1);
  EXPECT_DOUBLE_EQ(s.max_ms, 100);
}

TEST(Timer, EmptySummaryIsZero) {
  EXPECT_EQ(summarize({}).count, 0u);
}

}  // namespace
}  // namespace kf
