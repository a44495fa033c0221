// Where depth alone cannot fix the motion: the camera slides along a flat textured panel
// ("synthetic:scene=wall,trajectory=slide"), which leaves the motion along the panel and the
// turn about its normal to the colour. Depth-only ICP slides with the camera's motion unseen and
// says so (frames.csv's depth_degenerate); the RGB-D tracker follows the exact ground truth.
#include <gtest/gtest.h>

#include <functional>
#include <iostream>
#include <string>

#include "knobfusion/synth/synthetic_sequence.hpp"
#include "slam_test_util.hpp"

namespace kf {
namespace {

struct DegenerateRun {
  RunSummary summary;
  double ate_m = 0;
  std::size_t degenerate = 0, with_photometric = 0, tracked = 0;
  long photometric_terms = 0;  // over all frames
  long iterations = 0;         // LM iterations over all frames and levels
};

constexpr const char* kPanel = "synthetic:scene=wall,trajectory=slide,frames=90";

// The panel run (or `spec`'s) with the tracker's defaults, or RGB-D, changed by `adjust`.
DegenerateRun run_wall(bool rgbd, const std::function<void(PipelineConfig&)>& adjust = {},
                       const std::string& spec = kPanel) {
  const synth::SyntheticSequence sequence(synth::parse_synthetic_spec(spec));
  PipelineConfig config;
  config.icp.use_color = rgbd;
  if (adjust) adjust(config);
  const auto pipeline = test::make_cpu_pipeline(config, sequence.intrinsics());
  DegenerateRun run;
  run.summary = test::run_quietly(*pipeline, sequence);
  run.ate_m = compute_ate(*sequence.ground_truth(), pipeline->trajectory()).translation_m.rmse;
  for (const FrameLog& log : run.summary.log) {
    if (log.index == 0) continue;  // the first frame is not tracked
    ++run.tracked;
    run.degenerate += log.result.tracking.depth_degenerate;
    run.with_photometric += log.result.tracking.photometric_terms > 1000;
    run.photometric_terms += log.result.tracking.photometric_terms;
    run.iterations += log.result.tracking.iterations;
  }
  return run;
}

// The RGB-D tracker with the defaults, run once for the tests that compare against it.
const DegenerateRun& default_rgbd_run() {
  static const DegenerateRun run = run_wall(true);
  return run;
}

TEST(DegenerateTracking, DepthOnlySlidesAlongAPanelWhereRgbdHolds) {
  const DegenerateRun depth = run_wall(false);
  const DegenerateRun& rgbd = default_rgbd_run();
  std::cout << "ATE depth-only " << depth.ate_m * 1000 << " mm, RGB-D " << rgbd.ate_m * 1000
            << " mm; depth-only system degenerate in " << depth.degenerate << " of "
            << depth.tracked << " frames\n";
  // The camera travels 0.9 m; depth-only ICP (measured 0.26 m ATE) is lost along the panel.
  EXPECT_GT(depth.ate_m, 0.05);
  // ... and reports it: its system is degenerate in (nearly) every frame.
  EXPECT_GE(depth.degenerate, depth.tracked * 9 / 10);
  EXPECT_EQ(depth.summary.depth_degenerate, depth.degenerate);  // report.json's count
  // The photometric term constrains what the plane does not (measured 1.2 mm).
  EXPECT_EQ(rgbd.summary.tracking_failures, 0u);
  EXPECT_EQ(rgbd.summary.fused, 90u);
  EXPECT_LT(rgbd.ate_m, 0.015);
  EXPECT_EQ(rgbd.with_photometric, rgbd.tracked);
  // The geometry is just as degenerate for the RGB-D tracker: the report is about the depth.
  EXPECT_GE(rgbd.degenerate, rgbd.tracked * 9 / 10);
}

// --rgb-first-level 1: the photometric term on the coarser levels only, the finest level refined
// by depth alone (which has no information along the panel, so it keeps the coarse levels'
// estimate there).
TEST(DegenerateTracking, CoarseLevelsPhotometricAloneAlsoHold) {
  const DegenerateRun& all = default_rgbd_run();
  const DegenerateRun coarse = run_wall(true, [](PipelineConfig& c) { c.icp.rgb_first_level = 1; });
  std::cout << "ATE RGB-D on levels 0.. " << all.ate_m * 1000 << " mm, on levels 1.. "
            << coarse.ate_m * 1000 << " mm\n";
  EXPECT_EQ(coarse.summary.tracking_failures, 0u);
  EXPECT_LT(coarse.ate_m, 0.015);  // measured 4.1 mm
  // The terms reported are level 1's: a quarter of the pixels, but the panel's edges are as
  // long there in pixels (measured 55% of level 0's terms).
  EXPECT_EQ(coarse.with_photometric, coarse.tracked);
  EXPECT_LT(coarse.photometric_terms, all.photometric_terms * 3 / 4);
}

// --rgb-termination: a level with the photometric term ends once a step is short, taking it.
// ICP's end (0) evaluates the joint cost again to confirm such steps: more iterations for the
// same hold on the panel.
TEST(DegenerateTracking, EndingTheJointSolveEarlyHoldsWithFewerIterations) {
  const DegenerateRun& early = default_rgbd_run();
  const DegenerateRun icp_end =
      run_wall(true, [](PipelineConfig& c) { c.icp.rgb_termination = 0.0; });
  std::cout << "RGB-D early end: ATE " << early.ate_m * 1000 << " mm, " << early.iterations
            << " iterations; ICP's end: " << icp_end.ate_m * 1000 << " mm, " << icp_end.iterations
            << " iterations\n";
  EXPECT_EQ(icp_end.summary.tracking_failures, 0u);
  EXPECT_LT(icp_end.ate_m, 0.015);
  EXPECT_LT(early.ate_m, 0.015);
  EXPECT_LT(early.iterations, icp_end.iterations * 9 / 10);
}

// --rgb-reference model: the frame compared with the map's colour at the ray cast from the
// previous pose (the map fusing colour), at the weight docs/tracking.md measured for it.
TEST(DegenerateTracking, TheModelsColourAsTheReferenceAlsoHolds) {
  const DegenerateRun& frame = default_rgbd_run();
  const DegenerateRun model = run_wall(true, [](PipelineConfig& c) {
    c.icp.rgb_reference = RgbReference::kModel;
    c.icp.rgb_weight = 2e-2;
    c.fuse_color = c.map.with_color = true;
  });
  std::cout << "RGB-D against the previous frame: ATE " << frame.ate_m * 1000
            << " mm; against the model's colour: " << model.ate_m * 1000 << " mm\n";
  EXPECT_EQ(model.summary.tracking_failures, 0u);
  EXPECT_EQ(model.summary.fused, 90u);
  EXPECT_EQ(model.with_photometric, model.tracked);
  // Measured 0.18 mm, against 1.2 mm with the previous frame: the map's colour does not drift
  // with the frames.
  EXPECT_LT(model.ate_m, 0.002);
  EXPECT_LT(model.ate_m, frame.ate_m);
}

// rgb_channels = 3: red, green and blue each a term of their own, pooled in one mean.
TEST(DegenerateTracking, ThreeColourChannelsAlsoHold) {
  const DegenerateRun& luma = default_rgbd_run();
  const DegenerateRun rgb = run_wall(true, [](PipelineConfig& c) { c.icp.rgb_channels = 3; });
  std::cout << "RGB-D on luma: ATE " << luma.ate_m * 1000 << " mm; on three channels "
            << rgb.ate_m * 1000 << " mm, " << rgb.photometric_terms << " terms against "
            << luma.photometric_terms << "\n";
  EXPECT_EQ(rgb.summary.tracking_failures, 0u);
  EXPECT_LT(rgb.ate_m, 0.015);  // measured 1.2 mm, as on luma
  EXPECT_EQ(rgb.with_photometric, rgb.tracked);
  // Three terms per textured pixel where luma has one (each channel has the panel's edges).
  EXPECT_GT(rgb.photometric_terms, luma.photometric_terms * 2);
}

// Colour taken 15 ms after its depth in even frames and 15 ms before it in odd ones, each image
// stamped with its instant (as a Kinect v1's free-running streams are): resampling the colour
// at its depth's instant (align_color_time, the default) keeps the model reference on the panel;
// the colour as captured drags it along the panel.
TEST(DegenerateTracking, ColourOffItsDepthsInstantIsResampledThere) {
  const auto model_reference = [](bool align) {
    return [align](PipelineConfig& c) {
      c.icp.rgb_reference = RgbReference::kModel;
      c.icp.rgb_weight = 2e-2;
      c.fuse_color = c.map.with_color = true;
      c.align_color_time = align;
    };
  };
  const std::string jittered = std::string(kPanel) + ",color_jitter_ms=15";
  const DegenerateRun aligned = run_wall(true, model_reference(true), jittered);
  const DegenerateRun captured = run_wall(true, model_reference(false), jittered);
  std::cout << "model reference, colour +-15 ms off its depth: ATE resampled "
            << aligned.ate_m * 1000 << " mm, as captured " << captured.ate_m * 1000 << " mm\n";
  EXPECT_EQ(aligned.summary.tracking_failures, 0u);
  // Measured 1.2 mm against 4.6 mm (0.18 mm without the offsets: frame 0's colour, which has
  // no motion to be moved along, stays off in the map, and frame 1 is tracked on depth alone).
  EXPECT_LT(aligned.ate_m, 0.002);
  EXPECT_LT(aligned.ate_m, captured.ate_m / 2);
  // Frame 1 has no earlier motion to resample along: depth alone; every later frame has colour.
  EXPECT_EQ(aligned.with_photometric, aligned.tracked - 1);
}

}  // namespace
}  // namespace kf
