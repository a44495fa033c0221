// Corrupt frames in the middle of a sequence are reported and skipped, never fused, and the
// run goes on: tracking resumes at the next good frame and no NaN pose reaches the map.
#include <gtest/gtest.h>

#include "knobfusion/synth/synthetic_sequence.hpp"
#include "slam_test_util.hpp"

namespace kf {
namespace {

double pose_difference(const Pose& a, const Pose& b) {
  const Pose d = a.inverse() * b;
  return d.translation().norm() + rotation_angle_rad(d);
}

class CorruptFrames : public ::testing::Test {
 protected:
  static constexpr std::size_t kFrames = 45;
  synth::SyntheticSequence clean_{
      synth::parse_synthetic_spec("synthetic:frames=45,noise=kinect,color=0,seed=3")};
};

TEST_F(CorruptFrames, AreReportedSkippedAndTheRunContinues) {
  using test::Corruption;
  const test::CorruptedSequence sequence(clean_, {{12, Corruption::kAllZeros},
                                                  {13, Corruption::kAllNaN},
                                                  {16, Corruption::kSomeNaN},
                                                  {20, Corruption::kForeignScene},
                                                  {30, Corruption::kLoadError}});
  const auto pipeline = test::make_cpu_pipeline({}, sequence.intrinsics());
  const RunSummary summary = test::run_quietly(*pipeline, sequence);

  ASSERT_EQ(summary.frames, kFrames);  // the run went on to the end
  ASSERT_EQ(summary.log.size(), kFrames);
  EXPECT_EQ(summary.load_errors, 1u);
  EXPECT_EQ(summary.tracking_failures, 1u);
  EXPECT_EQ(summary.skipped_other, 2u);
  EXPECT_EQ(summary.fused, kFrames - 4);

  for (std::size_t i : {12u, 13u}) {
    const FrameResult& r = summary.log[i].result;
    EXPECT_FALSE(r.fused) << i;
    EXPECT_NE(r.skipped_reason.find("valid"), std::string::npos) << i << ": " << r.skipped_reason;
    EXPECT_LT(pose_difference(r.T_W_C, summary.log[11].result.T_W_C), 1e-12) << i;
  }
  // Scattered NaN readings are dropped; the rest of the frame is good.
  EXPECT_TRUE(summary.log[16].result.fused);
  EXPECT_GT(summary.log[16].result.preprocess.invalid_readings, 0);

  const FrameResult& foreign = summary.log[20].result;
  EXPECT_FALSE(foreign.fused);
  EXPECT_FALSE(foreign.tracking.ok);
  EXPECT_NE(foreign.skipped_reason.find("tracking failed"), std::string::npos)
      << foreign.skipped_reason;
  EXPECT_EQ(foreign.allocation.visible_blocks, 0);  // nothing of it reached the map
  EXPECT_LT(pose_difference(foreign.T_W_C, summary.log[19].result.T_W_C), 1e-12);
  // Tracking resumes with the next frame that agrees with the map.
  for (std::size_t i = 21; i < 30; ++i) EXPECT_TRUE(summary.log[i].result.fused) << i;

  EXPECT_NE(summary.log[30].load_error.find("frame_30.png"), std::string::npos)
      << summary.log[30].load_error;
  for (std::size_t i = 31; i < kFrames; ++i) EXPECT_TRUE(summary.log[i].result.fused) << i;

  // One trajectory entry per loaded frame, all of them rigid, and still accurate.
  EXPECT_EQ(pipeline->trajectory().size(), kFrames - 1);
  EXPECT_TRUE(test::all_poses_valid(pipeline->trajectory()));
  const AteResult ate = compute_ate(*clean_.ground_truth(), pipeline->trajectory());
  EXPECT_LT(ate.translation_m.rmse, 0.01);
}

// A sequence whose ground truth has a NaN pose: with poses from the ground truth, that frame is
// skipped rather than fused at NaN.
class NaNGroundTruth final : public Sequence {
 public:
  NaNGroundTruth(const Sequence& inner, std::size_t bad) : inner_(inner), bad_(bad) {}
  std::string name() const override { return inner_.name(); }
  std::size_t size() const override { return inner_.size(); }
  PinholeIntrinsics intrinsics() const override { return inner_.intrinsics(); }
  RgbdFrame load(std::size_t i) const override { return inner_.load(i); }
  const Trajectory* ground_truth() const override { return inner_.ground_truth(); }
  std::optional<Pose> ground_truth_pose(std::size_t i) const override {
    std::optional<Pose> p = inner_.ground_truth_pose(i);
    if (i == bad_ && p) p->translation().y() = std::numeric_limits<double>::quiet_NaN();
    return p;
  }

 private:
  const Sequence& inner_;
  std::size_t bad_;
};

TEST_F(CorruptFrames, NaNGroundTruthPoseNeverReachesTheMap) {
  const NaNGroundTruth sequence(clean_, 5);
  PipelineConfig config;
  config.pose_source = PoseSource::kGroundTruth;
  const auto pipeline = test::make_cpu_pipeline(config, sequence.intrinsics());
  const RunSummary summary = test::run_quietly(*pipeline, sequence, 10);
  ASSERT_EQ(summary.log.size(), 10u);
  EXPECT_FALSE(summary.log[5].result.fused);
  EXPECT_NE(summary.log[5].result.skipped_reason.find("not a valid"), std::string::npos)
      << summary.log[5].result.skipped_reason;
  EXPECT_EQ(summary.fused, 9u);
  EXPECT_TRUE(test::all_poses_valid(pipeline->trajectory()));
}

}  // namespace
}  // namespace kf
