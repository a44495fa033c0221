// End to end on the synthetic room with Kinect noise: the whole path tracked, ATE < 1 cm.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "knobfusion/synth/synthetic_sequence.hpp"
#include "slam_test_util.hpp"

namespace kf {
namespace {

TEST(SyntheticSlam, NoisyHandheldPathIsTrackedToBelowOneCentimetre) {
  const synth::SyntheticSequence sequence(
      synth::parse_synthetic_spec("synthetic:frames=120,noise=kinect,color=0"));
  const PipelineConfig config;  // the defaults: what `knobfusion run` does
  const auto pipeline = test::make_cpu_pipeline(config, sequence.intrinsics());
  const RunSummary summary = test::run_quietly(*pipeline, sequence);

  EXPECT_EQ(summary.frames, 120u);
  EXPECT_EQ(summary.tracking_failures, 0u);
  EXPECT_EQ(summary.fused, 120u);
  ASSERT_TRUE(test::all_poses_valid(pipeline->trajectory()));
  const AteResult ate = compute_ate(*sequence.ground_truth(), pipeline->trajectory());
  EXPECT_EQ(ate.matches.size(), 120u);
  EXPECT_LT(ate.translation_m.rmse, 0.01);
  std::cout << "ATE RMSE " << ate.translation_m.rmse * 1000 << " mm over " << ate.matches.size()
            << " frames\n";
  // A path worth tracking: the camera moves tens of centimetres, so a tracker that stood still
  // would fail the bound above.
  double extent_m = 0;
  for (const StampedPose& p : *sequence.ground_truth())
    extent_m = std::max(
        extent_m,
        (p.T_W_C.translation() - sequence.ground_truth()->front().T_W_C.translation()).norm());
  EXPECT_GT(extent_m, 0.1);
}

TEST(SyntheticSlam, ConstantVelocityPriorTracksTheSamePath) {
  const synth::SyntheticSequence sequence(
      synth::parse_synthetic_spec("synthetic:frames=40,noise=kinect,color=0,seed=7"));
  PipelineConfig config;
  config.motion_prior = 1.0;
  const auto pipeline = test::make_cpu_pipeline(config, sequence.intrinsics());
  const RunSummary summary = test::run_quietly(*pipeline, sequence);
  EXPECT_EQ(summary.tracking_failures, 0u);
  const AteResult ate = compute_ate(*sequence.ground_truth(), pipeline->trajectory());
  EXPECT_LT(ate.translation_m.rmse, 0.01);
}

}  // namespace
}  // namespace kf
