#include <gtest/gtest.h>

#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/pipeline/export_tum.hpp"
#include "knobfusion/synth/synthetic_sequence.hpp"
#include "test_util.hpp"

namespace kf {
namespace {

// The synthetic sequence written as TUM and read back by the TUM reader: the same depth to the
// format's 0.2 mm step, the same colour, the same ground truth.
TEST(ExportTum, RoundTripsThroughTheTumReader) {
  test::TempDir dir;
  const synth::SyntheticSequence seq(
      synth::parse_synthetic_spec("synthetic:width=640,height=480,frames=4"));
  const ExportStats stats = export_tum_folder(seq, dir.path().string(), 4);
  EXPECT_EQ(stats.frames, 4u);
  DatasetOptions options;
  options.half_resolution = false;
  options.load_color = true;
  const auto back = open_dataset_folder(dir.path().string(), options);
  ASSERT_EQ(back->size(), 4u);
  EXPECT_EQ(back->intrinsics(), seq.intrinsics());  // 640x480 is the ROS-default camera
  for (std::size_t i = 0; i < 4; ++i) {
    const RgbdFrame a = seq.load(i), b = back->load(i);
    ASSERT_EQ(a.depth_m.size(), b.depth_m.size());
    for (std::size_t p = 0; p < a.depth_m.size(); ++p)
      ASSERT_NEAR(a.depth_m[p], b.depth_m[p], 1.0 / 10000 + 1e-6);
    ASSERT_TRUE(b.color.has_value());
    EXPECT_EQ(a.color->pixels()[1000].g, b.color->pixels()[1000].g);
    const Pose d = *seq.ground_truth_pose(i) * back->ground_truth_pose(i)->inverse();
    EXPECT_LT(d.translation().norm(), 1e-6);
  }
}

// Colour taken at another instant than its depth keeps that instant through the export (rgb.txt),
// and the TUM reader hands it back.
TEST(ExportTum, ColourKeepsItsOwnTimestamp) {
  test::TempDir dir;
  const synth::SyntheticSequence seq(synth::parse_synthetic_spec(
      "synthetic:wall,slide,width=640,height=480,frames=3,color_jitter_ms=12"));
  export_tum_folder(seq, dir.path().string(), 3);
  DatasetOptions options;
  options.half_resolution = false;
  options.load_color = true;
  const auto back = open_dataset_folder(dir.path().string(), options);
  ASSERT_EQ(back->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const RgbdFrame a = seq.load(i), b = back->load(i);
    ASSERT_TRUE(b.color_timestamp_s.has_value());
    EXPECT_NEAR(*b.color_timestamp_s, *a.color_timestamp_s, 1e-6);
    EXPECT_NEAR(b.timestamp_s, a.timestamp_s, 1e-6);
  }
}

}  // namespace
}  // namespace kf
