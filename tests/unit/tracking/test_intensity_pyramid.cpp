// tracking/intensity_pyramid: luma, exposure, halving with holes, central-difference gradients.
#include <gtest/gtest.h>

#include <cmath>

#include "knobfusion/tracking/intensity_pyramid.hpp"

namespace kf {
namespace {

TEST(IntensityPyramid, LumaOfRgb) {
  ColorImage c(2, 1);
  c.at(0, 0) = {255, 255, 255};
  c.at(1, 0) = {255, 0, 0};
  const IntensityImage i = intensity_of(c);
  EXPECT_NEAR(i.at(0, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(i.at(1, 0), 0.299f, 1e-6f);
}

TEST(IntensityPyramid, ExposureNormalizationRemovesGainAndBias) {
  // The same view under two exposures (I' = 1.3 I + 0.05) normalizes to the same image.
  IntensityImage a(8, 8), b(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      a.at(x, y) = 0.2f + 0.05f * x + 0.01f * y * y;
      b.at(x, y) = 1.3f * a.at(x, y) + 0.05f;
    }
  a.at(3, 3) = b.at(3, 3) = -1.0f;  // a hole stays a hole and is not counted
  normalize_exposure(a);
  normalize_exposure(b);
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < 64; ++i) {
    if (i == 3 * 8 + 3) continue;
    EXPECT_NEAR(a[i], b[i], 1e-5f) << i;
    sum += a[i], sum_sq += a[i] * a[i];
  }
  EXPECT_EQ(a.at(3, 3), -1.0f);
  EXPECT_NEAR(sum / 63, kNormalizedMean, 1e-5);
  EXPECT_NEAR(std::sqrt(sum_sq / 63 - (sum / 63) * (sum / 63)), kNormalizedSd, 1e-5);
  IntensityImage flat(4, 4, 0.3f);  // no contrast: left as it is
  normalize_exposure(flat);
  EXPECT_EQ(flat.at(1, 1), 0.3f);
}

TEST(IntensityPyramid, HalvingAveragesAndKeepsHoles) {
  IntensityImage i(4, 2, 0.5f);
  i.at(0, 0) = 0.1f, i.at(1, 0) = 0.3f, i.at(0, 1) = 0.5f, i.at(1, 1) = 0.7f;
  i.at(3, 1) = -1.0f;
  const IntensityImage h = downsample_intensity(i);
  ASSERT_EQ(h.width(), 2);
  ASSERT_EQ(h.height(), 1);
  EXPECT_FLOAT_EQ(h.at(0, 0), 0.4f);
  EXPECT_FLOAT_EQ(h.at(1, 0), -1.0f);
}

TEST(IntensityPyramid, GradientsOfARampAndNextToHoles) {
  IntensityImage ramp(6, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 6; ++x) ramp.at(x, y) = 0.1f + 0.02f * x - 0.03f * y;
  ramp.at(4, 2) = -1.0f;
  IntensityImage gx, gy;
  intensity_gradients(ramp, gx, gy);
  EXPECT_NEAR(gx.at(2, 2), 0.02f, 1e-6f);
  EXPECT_NEAR(gy.at(2, 2), -0.03f, 1e-6f);
  EXPECT_EQ(gx.at(3, 2), 0.0f);  // its right neighbour has no intensity
  EXPECT_EQ(gx.at(0, 2), 0.0f);  // border
  EXPECT_EQ(gy.at(2, 4), 0.0f);
}

TEST(IntensityPyramid, LevelsHalveAndReuseBuffers) {
  ColorImage c(16, 8, {100, 150, 200});
  IntensityPyramid p;
  build_intensity_pyramid(c, 3, p);
  ASSERT_EQ(p.levels.size(), 3u);
  EXPECT_EQ(p.levels[2].intensity.width(), 4);
  EXPECT_EQ(p.levels[2].grad_x.height(), 2);
  EXPECT_NEAR(p.levels[2].intensity.at(1, 1), (0.299f * 100 + 0.587f * 150 + 0.114f * 200) / 255,
              1e-5f);
  const float* grad_buffer = p.levels[0].grad_x.data();
  build_intensity_pyramid(c, 3, p);
  EXPECT_EQ(p.levels[0].grad_x.data(), grad_buffer);
}

// The model's colour (--rgb-reference model) goes on the frame's exposure scale: the map the
// frame was normalised with, applied to the model, so that the same surface under the same
// exposure compares equal; no colour (w = 0) is no intensity.
TEST(IntensityPyramid, TheModelsColourTakesTheFramesExposureMap) {
  ColorImage frame_color(8, 4);
  Image<Float4> model(8, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const auto v = static_cast<unsigned char>(40 + 20 * x + 5 * y);
      frame_color.at(x, y) = {v, v, v};
      model.at(x, y) = Float4{float(v), float(v), float(v), 1.0f};
    }
  model.at(5, 1).w = 0.0f;
  IntensityPyramid frame, reference;
  const ExposureMap exposure = build_intensity_pyramid(frame_color, 2, frame, true);
  EXPECT_NE(exposure.scale, 1.0f);  // the frame was normalised
  build_intensity_pyramid(model, 2, reference, exposure);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      if (x == 5 && y == 1) continue;
      EXPECT_NEAR(reference.levels[0].intensity.at(x, y), frame.levels[0].intensity.at(x, y), 1e-6f)
          << x << "," << y;
    }
  EXPECT_EQ(reference.levels[0].intensity.at(5, 1), -1.0f);
  EXPECT_EQ(reference.levels[1].intensity.at(2, 0), -1.0f);  // the hole's 2x2 block
  EXPECT_NEAR(reference.levels[1].intensity.at(0, 0), frame.levels[1].intensity.at(0, 0), 1e-6f);
  // Raw (no normalisation): the identity map, the model's luma as it is.
  const ExposureMap raw = build_intensity_pyramid(frame_color, 2, frame, false);
  build_intensity_pyramid(model, 2, reference, raw);
  EXPECT_NEAR(reference.levels[0].intensity.at(1, 0), 60.0f / 255.0f, 1e-6f);
}

// rgb_channels = 3: a pyramid per colour channel, each the channel in [0, 1], from the frame's
// colour and from the model's alike.
TEST(IntensityPyramid, OneChannelOfTheColour) {
  ColorImage frame_color(4, 2);
  Image<Float4> model(4, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      const auto r = static_cast<unsigned char>(10 + 60 * x),
                 g = static_cast<unsigned char>(200 - 50 * y);
      frame_color.at(x, y) = {r, g, 7};
      model.at(x, y) = Float4{float(r), float(g), 7.0f, 1.0f};
    }
  IntensityPyramid red, green, blue, luma, model_green;
  build_intensity_pyramid(frame_color, 1, red, false, 0.0f, ColorChannel::kRed);
  build_intensity_pyramid(frame_color, 1, green, false, 0.0f, ColorChannel::kGreen);
  build_intensity_pyramid(frame_color, 1, blue, false, 0.0f, ColorChannel::kBlue);
  build_intensity_pyramid(frame_color, 1, luma, false, 0.0f);
  build_intensity_pyramid(model, 1, model_green, ExposureMap{}, 0.0f, ColorChannel::kGreen);
  EXPECT_NEAR(red.levels[0].intensity.at(2, 1), 130.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(green.levels[0].intensity.at(2, 1), 150.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(blue.levels[0].intensity.at(2, 1), 7.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(model_green.levels[0].intensity.at(2, 1), 150.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(luma.levels[0].intensity.at(2, 1), (0.299f * 130 + 0.587f * 150 + 0.114f * 7) / 255,
              1e-6f);
}

}  // namespace
}  // namespace kf
