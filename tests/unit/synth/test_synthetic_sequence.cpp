// SyntheticSequence: frames on demand, ground truth, determinism.
#include <gtest/gtest.h>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/synthetic_sequence.hpp"

namespace kf::synth {
namespace {

SyntheticOptions small(const std::string& spec) {
  return parse_synthetic_spec(spec + ",width=80,height=60");
}

TEST(SyntheticSequence, DefaultIsTheHandheldNoisyColourSequence) {
  const SyntheticSequence sequence;
  EXPECT_EQ(sequence.size(), 300u);
  EXPECT_EQ(sequence.name(), to_spec(SyntheticOptions{}));
  EXPECT_EQ(sequence.intrinsics(), default_synthetic_intrinsics());
  EXPECT_EQ(sequence.scene().name(), "room");
  ASSERT_NE(sequence.ground_truth(), nullptr);
  EXPECT_EQ(sequence.ground_truth()->size(), 300u);
  EXPECT_DOUBLE_EQ(sequence.frame_period_s(), 1.0 / 30.0);
}

TEST(SyntheticSequence, LoadRendersTheGroundTruthPose) {
  const SyntheticSequence sequence(small("synthetic:orbit,frames=20,noise=none"));
  const RgbdFrame frame = sequence.load(7);
  EXPECT_EQ(frame.index, 7u);
  EXPECT_DOUBLE_EQ(frame.timestamp_s, 7 / 30.0);
  EXPECT_NE(frame.source.find("#7"), std::string::npos);
  ASSERT_TRUE(frame.color);
  const Pose T_W_C = *sequence.ground_truth_pose(7);
  EXPECT_EQ(T_W_C.matrix(), (*sequence.ground_truth())[7].T_W_C.matrix());
  // Noise off: load() is exactly the clean rendering at the ground-truth pose.
  const RenderedFrame expected = render_frame(sequence.scene(), sequence.intrinsics(), T_W_C);
  EXPECT_EQ(frame.depth_m.pixels(), expected.depth_m.pixels());
  EXPECT_EQ(frame.depth_m.pixels(), sequence.render_clean(7).depth_m.pixels());
  for (int v = 0; v < 60; v += 7) {
    for (int u = 0; u < 80; u += 7) {
      const Eigen::Vector3d p_W =
          T_W_C * sequence.intrinsics().backproject(u, v, frame.depth_m.at(u, v)).cast<double>();
      EXPECT_LT(std::abs(sequence.scene().sdf(p_W)), 1e-5);
    }
  }
}

TEST(SyntheticSequence, NoisyFramesAreDeterministicPerSeedAndIndependentOfLoadOrder) {
  const SyntheticSequence a(small("synthetic:frames=5,seed=4"));
  const SyntheticSequence b(small("synthetic:frames=5,seed=4"));
  const SyntheticSequence c(small("synthetic:frames=5,seed=5"));
  const auto later_first = b.load(3);
  EXPECT_EQ(a.load(3).depth_m.pixels(), later_first.depth_m.pixels());
  EXPECT_NE(a.load(3).depth_m.pixels(), a.load(2).depth_m.pixels());
  EXPECT_NE(a.load(0).depth_m.pixels(), c.load(0).depth_m.pixels());
  // Noisy depth stays close to the clean one where both have a reading.
  const RgbdFrame noisy = a.load(3);
  const RenderedFrame clean = a.render_clean(3);
  int valid = 0, differ = 0;
  for (std::size_t i = 0; i < noisy.depth_m.size(); ++i) {
    if (noisy.depth_m[i] == 0) continue;
    ++valid;
    differ += noisy.depth_m[i] != clean.depth_m[i];
  }
  EXPECT_GT(valid, 0.8 * noisy.depth_m.size());
  EXPECT_GT(differ, 0.9 * valid);
}

TEST(SyntheticSequence, OutOfRangeFramesAreErrorsNotCrashes) {
  const SyntheticSequence sequence(small("synthetic:frames=3"));
  EXPECT_FALSE(sequence.ground_truth_pose(3));
  try {
    sequence.load(3);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), sequence.name());
    EXPECT_NE(std::string(e.what()).find("frame 3 out of range"), std::string::npos);
  }
  EXPECT_THROW(sequence.render_clean(99), InputError);
}

// color_jitter_ms: even frames' colour from the camera that much later, odd frames' earlier,
// each stamped with its instant; the depth stays at the frame's own.
TEST(SyntheticSequence, JitteredColourIsRenderedAtItsOwnInstant) {
  const SyntheticSequence plain(small("synthetic:wall,slide,frames=3,noise=none"));
  const SyntheticSequence jittered(
      small("synthetic:wall,slide,frames=3,noise=none,color_jitter_ms=15"));
  for (std::size_t i : {0u, 1u}) {
    const RgbdFrame a = plain.load(i), b = jittered.load(i);
    EXPECT_FALSE(a.color_timestamp_s);
    ASSERT_TRUE(b.color_timestamp_s);
    EXPECT_NEAR(*b.color_timestamp_s - b.timestamp_s, i == 0 ? 0.015 : -0.015, 1e-12);
    EXPECT_EQ(a.depth_m.pixels(), b.depth_m.pixels());
    // The camera slides 0.3 m/s along the panel: 4.5 mm in 15 ms, about a pixel at 1 m.
    int differing = 0;
    for (std::size_t p = 0; p < a.color->size(); ++p)
      differing += a.color->pixels()[p].r != b.color->pixels()[p].r;
    EXPECT_GT(differing, static_cast<int>(a.color->size() / 50)) << "frame " << i;
  }
}

TEST(SyntheticSequence, ColourCanBeTurnedOffAndBadIntrinsicsAreRejected) {
  EXPECT_FALSE(SyntheticSequence(small("synthetic:frames=1,color=0")).load(0).color);
  SyntheticOptions bad;
  bad.intrinsics.fx = 0;
  EXPECT_THROW(SyntheticSequence{bad}, Error);
  bad = SyntheticOptions{};
  bad.scene = "garden";
  EXPECT_THROW(SyntheticSequence{bad}, Error);
}

}  // namespace
}  // namespace kf::synth
