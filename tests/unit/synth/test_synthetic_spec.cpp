// Parsing "synthetic[:...]" input specs.
#include <gtest/gtest.h>

#include "knobfusion/core/error.hpp"
#include "knobfusion/synth/synthetic_options.hpp"

namespace kf::synth {
namespace {

TEST(SyntheticSpec, PlainSyntheticIsTheSystemDefault) {
  const SyntheticOptions o = parse_synthetic_spec("synthetic");
  EXPECT_EQ(o.scene, "room");
  EXPECT_EQ(o.trajectory, TrajectoryKind::kHandheld);
  EXPECT_EQ(o.frames, 300u);
  EXPECT_TRUE(o.noise);
  EXPECT_TRUE(o.with_color);
  EXPECT_EQ(o.intrinsics.width, 320);
  EXPECT_EQ(o.intrinsics.height, 240);
  EXPECT_EQ(o.intrinsics.fx, 262.5f);
  EXPECT_EQ(o.intrinsics.fy, 262.5f);
  EXPECT_EQ(o.intrinsics.cx, 159.5f);
  EXPECT_EQ(o.intrinsics.cy, 119.5f);
  EXPECT_TRUE(o == SyntheticOptions{});
}

TEST(SyntheticSpec, ParsesKeysAndBareWords) {
  const SyntheticOptions o =
      parse_synthetic_spec("synthetic:trajectory=orbit,frames=120,noise=kinect,seed=3,color=1");
  EXPECT_EQ(o.trajectory, TrajectoryKind::kOrbit);
  EXPECT_EQ(o.frames, 120u);
  EXPECT_TRUE(o.noise);
  EXPECT_EQ(o.seed, 3u);
  EXPECT_TRUE(o.with_color);

  EXPECT_EQ(parse_synthetic_spec("synthetic:handheld").trajectory, TrajectoryKind::kHandheld);
  EXPECT_EQ(parse_synthetic_spec("synthetic:orbit").trajectory, TrajectoryKind::kOrbit);
  EXPECT_EQ(parse_synthetic_spec("synthetic:wall,slide").trajectory, TrajectoryKind::kSlide);
  EXPECT_EQ(parse_synthetic_spec("synthetic:wall,slide").scene, "wall");
  EXPECT_EQ(parse_synthetic_spec("synthetic:sphere_room,orbit").scene, "sphere_room");
  const SyntheticOptions clean = parse_synthetic_spec("synthetic:noise=none,color=off");
  EXPECT_FALSE(clean.noise);
  EXPECT_FALSE(clean.with_color);
  EXPECT_EQ(parse_synthetic_spec("synthetic:seed=18446744073709551615").seed, UINT64_MAX);
}

TEST(SyntheticSpec, ResolutionRescalesIntrinsicsUnlessGiven) {
  const PinholeIntrinsics full = parse_synthetic_spec("synthetic:width=640,height=480").intrinsics;
  EXPECT_EQ(full.width, 640);
  EXPECT_EQ(full.fx, 525.0f);
  EXPECT_EQ(full.cx, 319.5f);
  EXPECT_EQ(full.cy, 239.5f);
  const PinholeIntrinsics custom =
      parse_synthetic_spec("synthetic:width=640,height=480,fx=500,fy=501,cx=320,cy=240.25")
          .intrinsics;
  EXPECT_EQ(custom.fx, 500.0f);
  EXPECT_EQ(custom.fy, 501.0f);
  EXPECT_EQ(custom.cx, 320.0f);
  EXPECT_EQ(custom.cy, 240.25f);
}

TEST(SyntheticSpec, CanonicalSpecRoundTrips) {
  for (const char* spec :
       {"synthetic", "synthetic:orbit,frames=7,noise=none,seed=9,color=0",
        "synthetic:sphere_room,width=160,height=120,fx=131.25", "synthetic:wall,slide,frames=30",
        "synthetic:wall,slide,color_jitter_ms=-12.5"}) {
    const SyntheticOptions o = parse_synthetic_spec(spec);
    EXPECT_TRUE(parse_synthetic_spec(to_spec(o)) == o) << spec << " -> " << to_spec(o);
  }
  EXPECT_EQ(to_spec(SyntheticOptions{}),
            "synthetic:scene=room,trajectory=handheld,frames=300,width=320,height=240,fx=262.5,"
            "fy=262.5,cx=159.5,cy=119.5,noise=kinect,seed=1,color=1,color_jitter_ms=0");
  EXPECT_EQ(parse_synthetic_spec("synthetic:color_jitter_ms=15").color_jitter_ms, 15.0);
}

void expect_error(const std::string& spec, const std::string& fragment) {
  try {
    parse_synthetic_spec(spec);
    ADD_FAILURE() << "no error for " << spec;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(spec), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << what;
  }
}

TEST(SyntheticSpec, RejectsBadSpecsWithClearMessages) {
  expect_error("synth", "expected 'synthetic'");
  expect_error("synthetics", "expected 'synthetic'");
  expect_error("tum:foo", "expected 'synthetic'");
  expect_error("synthetic:", "nothing after ':'");
  expect_error("synthetic:frames=3,", "empty item");
  expect_error("synthetic:,frames=3", "empty item");
  expect_error("synthetic:speed=2", "unknown key 'speed'");
  expect_error("synthetic:speed=2", "known: scene, trajectory, frames");
  expect_error("synthetic:spiral", "'spiral' is neither a trajectory");
  expect_error("synthetic:trajectory=spiral", "unknown trajectory 'spiral'");
  expect_error("synthetic:scene=garden", "unknown scene 'garden'");
  expect_error("synthetic:noise=gaussian", "unknown noise 'gaussian'");
  expect_error("synthetic:frames=0", "frames='0' is not an integer in [1, 1000000]");
  expect_error("synthetic:frames=12x", "frames='12x'");
  expect_error("synthetic:frames=-5", "frames='-5'");
  expect_error("synthetic:frames=", "'frames' has an empty value");
  expect_error("synthetic:width=99999", "width='99999'");
  expect_error("synthetic:seed=18446744073709551616", "seed=");
  expect_error("synthetic:fx=0", "fx='0' is not a positive number");
  expect_error("synthetic:cx=nan", "cx='nan'");
  expect_error("synthetic:color=maybe", "color='maybe' is not a boolean");
  expect_error("synthetic:color_jitter_ms=101",
               "color_jitter_ms='101' is not a number in [-100, 100]");
  expect_error("synthetic:color_jitter_ms=fast", "color_jitter_ms='fast'");
  expect_error("synthetic:frames=3,frames=4", "'frames' given twice");
  expect_error("synthetic:orbit,trajectory=handheld", "'trajectory' given twice");
}

}  // namespace
}  // namespace kf::synth
