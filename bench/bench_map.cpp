// Per-stage cost of the CPU reference backend on TUM fr1/xyz at the paper's settings (320x240,
// 1 cm voxels, mu 2 cm, ground-truth poses). A frozen benchmark: frames 0..kFrames-1, the map
// built by fusing all of them once, then each iteration runs one stage for the next frame of
// the cycle (its visible list rebuilt untimed first). Settings: do not modify, or results in
// docs/benchmarks.md stop being comparable.
#include <benchmark/benchmark.h>

#include <vector>

#include "fr1_fixture.hpp"
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/pipeline/preprocess.hpp"
#include "knobfusion/tracking/color_time_alignment.hpp"
#include "knobfusion/tracking/depth_pyramid.hpp"
#include "thread_limited_main.hpp"

namespace {

using kf::bench::built_map;
using kf::bench::cycle_frames;
using kf::bench::fr1_frames;
using kf::bench::Fr1Frames;
using kf::bench::map_frame;
using kf::bench::models;

void BM_Preprocess(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  kf::DepthImage out;
  cycle_frames(
      state, *f, [](std::size_t) {},
      [&](std::size_t i) { kf::preprocess_depth(f->raw_depth[i], kf::PreprocessConfig{}, out); });
}

void BM_Allocate(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  static const auto backend = built_map(*f);
  cycle_frames(
      state, *f, [](std::size_t) {},
      [&](std::size_t i) { benchmark::DoNotOptimize(backend->allocate(map_frame(*f, i))); });
}

void BM_Fuse(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  static const auto backend = built_map(*f);
  kf::bench::fuse_stage(state, *f, *backend);
  state.counters["visible_blocks"] =
      static_cast<double>(backend->allocator().visible_slots().size());
}

void raycast_stage(benchmark::State& state, const kf::RaycastSettings& settings) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  static const auto backend = built_map(*f);
  kf::bench::raycast_stage(state, *f, *backend, settings);
}

// Range image + march + normals, interpolate and refine on (the paper's defaults).
void BM_Raycast(benchmark::State& state) {
  raycast_stage(state, kf::RaycastSettings{});
}
// The paper's RaycastO3: nearest reads, no refine.
void BM_RaycastO3(benchmark::State& state) {
  kf::RaycastSettings s;
  s.interpolate = false;
  s.refine = false;
  raycast_stage(state, s);
}

void BM_RangeImage(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  static const auto backend = built_map(*f);
  kf::RangeImage range;
  cycle_frames(
      state, *f, [&](std::size_t i) { backend->allocate(map_frame(*f, i)); },
      [&](std::size_t i) {
        kf::build_range_image(backend->map(), backend->allocator().visible_slots(), f->K,
                              f->T_W_C[i], 0.05f, range);
      });
}

void BM_DepthPyramid(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  kf::DepthPyramid pyramid;
  cycle_frames(
      state, *f, [](std::size_t) {},
      [&](std::size_t i) { kf::build_depth_pyramid(f->depth[i], f->K, 5, pyramid); });
}

// Frame i's intensity pyramid as the RGB-D tracker builds it (default settings).
void BM_IntensityPyramid(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  const kf::IcpTrackerConfig config;
  kf::IntensityPyramid pyramid;
  cycle_frames(
      state, *f, [](std::size_t) {},
      [&](std::size_t i) {
        kf::build_intensity_pyramid(f->color[i], config.num_levels, pyramid,
                                    config.rgb_normalize_exposure, config.rgb_min_gradient);
      });
}

// Frame i's colour resampled at its depth's instant (tracking/color_time_alignment.hpp), moved
// as by 15 ms of a hand-held camera's motion (0.3 m/s, 20 degrees/s).
void BM_ColorTimeAlignment(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  const kf::Vector6d velocity = (kf::Vector6d() << 0.2, -0.15, 0.15, 0.2, 0.2, -0.1).finished();
  const kf::Pose T_D_Cc = kf::se3_exp(velocity * 0.015);
  kf::ColorImage aligned;
  cycle_frames(
      state, *f, [](std::size_t) {},
      [&](std::size_t i) {
        kf::align_color_to_depth_time(f->color[i], f->depth[i], f->K, T_D_Cc, aligned);
      });
}

// One finest-level ICP reduction: frame i at its ground-truth pose against the model of i-1.
void BM_IcpReduction(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  const auto& maps = models(*f);
  kf::CpuIcpBackend icp;
  std::vector<kf::DepthPyramid> pyramids(f->depth.size());
  for (std::size_t i = 0; i < f->depth.size(); ++i)
    kf::build_depth_pyramid(f->depth[i], f->K, 1, pyramids[i]);
  kf::IcpPassSettings pass;
  pass.params.dist_sq_threshold_m2 = 0.002f;
  cycle_frames(
      state, *f, [](std::size_t) {},
      [&](std::size_t i) {
        const std::size_t prev = i == 0 ? f->depth.size() - 1 : i - 1;
        kf::IcpLevelData level;
        level.depth_m = &pyramids[i].levels[0].depth_m;
        level.normals_C = &pyramids[i].levels[0].normals_C;
        level.K = f->K;
        level.model_points_W = &maps[prev].points_W;
        level.model_normals_W = &maps[prev].normals_W;
        level.K_model = f->K;
        level.T_W_V = maps[prev].T_W_C;
        benchmark::DoNotOptimize(icp.compute(level, f->T_W_C[i], pass).count);
      });
}

// The whole tracker (default settings): pyramid of frame i, tracked against the model of i-1
// from the pose of i-1.
void BM_Track(benchmark::State& state) {
  kf::CpuIcpBackend icp;
  kf::bench::track_stage(state, icp);
}

// The same with the RGB-D tracker (--track rgbd): BM_TrackRgbd / BM_Track is its cost ratio.
void BM_TrackRgbd(benchmark::State& state) {
  kf::CpuIcpBackend icp;
  kf::bench::track_stage(state, icp, true);
}

// Wall time, and CPU time of all threads (the work, whatever else the machine is running).
#define KF_STAGE_BENCHMARK(fn) \
  BENCHMARK(fn)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()
KF_STAGE_BENCHMARK(BM_Preprocess);
KF_STAGE_BENCHMARK(BM_Allocate);
KF_STAGE_BENCHMARK(BM_Fuse);
KF_STAGE_BENCHMARK(BM_RangeImage);
KF_STAGE_BENCHMARK(BM_Raycast);
KF_STAGE_BENCHMARK(BM_RaycastO3);
KF_STAGE_BENCHMARK(BM_DepthPyramid);
KF_STAGE_BENCHMARK(BM_IntensityPyramid);
KF_STAGE_BENCHMARK(BM_ColorTimeAlignment);
KF_STAGE_BENCHMARK(BM_IcpReduction);
KF_STAGE_BENCHMARK(BM_Track);
KF_STAGE_BENCHMARK(BM_TrackRgbd);

}  // namespace

int main(int argc, char** argv) {
  return kf::bench::run_with_thread_limit(argc, argv);
}
