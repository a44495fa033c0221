#pragma once
// The stage benchmarks' frozen input (bench_map, bench_opencl): frames 0..kFrames-1 of TUM
// fr1/xyz with ground truth, preprocessed at the paper's settings (tests/lib/fr1_frames); a map
// with all of them fused in order; each frame's model maps cast once; the loop that times one stage
// per frame; and the track stage on any ICP backend.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "fr1_frames.hpp"  // tests/lib: the loader the parity tests use too
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/tracking/depth_pyramid.hpp"
#include "knobfusion/tracking/icp_tracker.hpp"
#include "knobfusion/tracking/intensity_pyramid.hpp"

namespace kf::bench {

constexpr std::size_t kFrames = 60;

using Fr1Frames = kf::test::Fr1Frames;

// Frames 0..kFrames-1 with ground truth and colour, loaded once per process; null when the data
// is missing.
inline const Fr1Frames* fr1_frames(benchmark::State& state) {
  static const Fr1Frames frames = kf::test::load_fr1_frames(kFrames, 1, true);
  if (frames.depth.empty()) {
    state.SkipWithError("TUM fr1/xyz not found under KF_DATA_DIR");
    return nullptr;
  }
  return &frames;
}

inline kf::MapFrame map_frame(const Fr1Frames& f, std::size_t i) {
  return kf::MapFrame{&f.depth[i], nullptr, f.K, f.T_W_C[i]};
}

// Runs `stage(frame index)` once per iteration, timing only it; `prepare` runs untimed before.
template <class Prepare, class Stage>
void cycle_frames(benchmark::State& state, const Fr1Frames& f, Prepare&& prepare, Stage&& stage) {
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    prepare(i);
    state.ResumeTiming();
    stage(i);
    i = (i + 1) % f.depth.size();
  }
  state.SetItemsProcessed(state.iterations());
}

// Fuses every frame, in order, into `backend`: the steady state of a run.
inline void fuse_all(kf::MapBackend& backend, const Fr1Frames& f) {
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    backend.allocate(map_frame(f, i));
    backend.integrate(map_frame(f, i));
  }
}

// A CPU backend with every frame fused in order.
inline std::unique_ptr<kf::CpuMapBackend> built_map(const Fr1Frames& f) {
  auto backend = std::make_unique<kf::CpuMapBackend>(kf::MapConfig{});
  fuse_all(*backend, f);
  return backend;
}

// The model maps of every frame's view, cast once (the tracking benchmarks' input).
inline const std::vector<kf::RaycastResult>& models(const Fr1Frames& f) {
  static const std::vector<kf::RaycastResult> out = [&] {
    const auto backend = built_map(f);
    std::vector<kf::RaycastResult> maps(f.depth.size());
    for (std::size_t i = 0; i < f.depth.size(); ++i) {
      backend->allocate(map_frame(f, i));
      backend->raycast(f.K, f.T_W_C[i], kf::RaycastSettings{}, maps[i]);
    }
    return maps;
  }();
  return out;
}

// Fuses frame after frame into a backend holding the built map (its visible list rebuilt
// untimed first).
inline void fuse_stage(benchmark::State& state, const Fr1Frames& f, kf::MapBackend& backend) {
  cycle_frames(
      state, f, [&](std::size_t i) { backend.allocate(map_frame(f, i)); },
      [&](std::size_t i) { backend.integrate(map_frame(f, i)); });
}

// Casts each frame's view through a backend holding the built map.
inline void raycast_stage(benchmark::State& state, const Fr1Frames& f, kf::MapBackend& backend,
                          const kf::RaycastSettings& settings) {
  kf::RaycastResult result;
  cycle_frames(
      state, f, [&](std::size_t i) { backend.allocate(map_frame(f, i)); },
      [&](std::size_t i) { backend.raycast(f.K, f.T_W_C[i], settings, result); });
}

// The whole track stage as the pipeline times it: frame i's pyramid, then ICP over 5 levels
// against the model of frame i-1 (frame 1's for frame 0), from the pose of that frame. With
// `rgbd`, the RGB-D tracker (IcpTrackerConfig::use_color): frame i's intensity pyramid is built
// in the timed stage too, and frame i-1's (built untimed) is the photometric reference, as in
// the pipeline, where the previous frame's pyramid is kept.
inline void track_stage(benchmark::State& state, kf::IcpBackend& icp, bool rgbd = false) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  const auto& maps = models(*f);
  kf::IcpTrackerConfig config;
  config.use_color = rgbd;
  kf::IcpTracker tracker(config, icp);
  kf::DepthPyramid pyramid;
  kf::IntensityPyramid intensity, reference;
  long iterations = 0;  // LM iterations over all levels, reported per frame
  const auto build_intensity = [&](std::size_t i, kf::IntensityPyramid& out) {
    kf::build_intensity_pyramid(f->color[i], config.num_levels, out, config.rgb_normalize_exposure,
                                config.rgb_min_gradient);
  };
  cycle_frames(
      state, *f,
      [&](std::size_t i) {
        if (rgbd) build_intensity(i == 0 ? 1 : i - 1, reference);
      },
      [&](std::size_t i) {
        const std::size_t prev = i == 0 ? 1 : i - 1;
        kf::build_depth_pyramid(f->depth[i], f->K, config.num_levels, pyramid);
        if (rgbd) build_intensity(i, intensity);
        const kf::PhotometricFrames rgb{&intensity, &reference, f->T_W_C[prev], {}};
        iterations +=
            tracker.track(pyramid, maps[prev], f->T_W_C[prev], rgbd ? &rgb : nullptr).iterations;
      });
  state.counters["icp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

}  // namespace kf::bench
