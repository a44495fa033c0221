// The OpenCL kernels against the CPU backend, stage by stage, in one process on the frozen
// fr1/xyz input of bench_map (fr1_fixture.hpp): each OpenCL benchmark builds its own map on the
// device from the same frames, then times the stage as the pipeline runs it (uploads, kernels,
// read-backs). The CPU figures of the same run make the ratio docs/benchmarks.md reports.
// Knob sets: the cpu-fast preset, and for ICP also the fastest design with nearest lookups.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "fr1_fixture.hpp"
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/opencl/knobs/presets.hpp"
#include "knobfusion/backend/opencl/opencl_icp_backend.hpp"
#include "knobfusion/backend/opencl/opencl_map_backend.hpp"
#include "knobfusion/core/error.hpp"
#include "thread_limited_main.hpp"

namespace {

using kf::bench::cycle_frames;
using kf::bench::fr1_frames;
using kf::bench::Fr1Frames;
using kf::bench::map_frame;
using kf::bench::track_stage;

// ICP with nearest model lookups (docs/benchmarks.md: the fastest ICP design on PoCL).
constexpr const char* kIcpNearest =
    "point_interpolation=0,normal_interpolation=0,nabla_unroll=0,hessian_unroll=0,branch=0,"
    "nabla_sumtype=unrolled,hessian_sumtype=unrolled,shift_register=2,flatten_loop=1,use_wi=1,"
    "wg_size=32,pixel_vector=16";

std::shared_ptr<kf::ClDevice> device(benchmark::State& state) {
  static const std::shared_ptr<kf::ClDevice> d = []() -> std::shared_ptr<kf::ClDevice> {
    try {
      return kf::ClDevice::open("");
    } catch (const kf::Error&) {
      return nullptr;
    }
  }();
  if (!d) state.SkipWithError("no OpenCL device");
  return d;
}

kf::OpenClMapKnobs cpu_fast_map_knobs() {
  const kf::KnobPreset& p = kf::knob_preset("cpu-fast");
  kf::OpenClMapKnobs k;
  k.fusion = p.fusion;
  k.raycast = p.raycast;
  k.combined = p.combined;
  return k;
}

// An OpenCL map backend with every frame fused, built once per process.
kf::OpenClMapBackend* device_map(benchmark::State& state, const Fr1Frames& f) {
  static std::unique_ptr<kf::OpenClMapBackend> backend;
  if (!backend) {
    const auto d = device(state);
    if (!d) return nullptr;
    backend = std::make_unique<kf::OpenClMapBackend>(kf::MapConfig{}, d, cpu_fast_map_knobs(),
                                                     f.K.width, f.K.height);
    kf::bench::fuse_all(*backend, f);
  }
  return backend.get();
}

void BM_FuseCpu(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  static const auto backend = kf::bench::built_map(*f);
  cycle_frames(
      state, *f, [&](std::size_t i) { backend->allocate(map_frame(*f, i)); },
      [&](std::size_t i) { backend->integrate(map_frame(*f, i)); });
}

void BM_FuseOpenCl(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  kf::OpenClMapBackend* backend = device_map(state, *f);
  if (!backend) return;
  cycle_frames(
      state, *f, [&](std::size_t i) { backend->allocate(map_frame(*f, i)); },
      [&](std::size_t i) { backend->integrate(map_frame(*f, i)); });
}

// Interpolated and refined on both (cpu-fast's ray-casting knobs; the CPU's defaults).
void BM_RaycastCpu(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  static const auto backend = kf::bench::built_map(*f);
  kf::RaycastResult out;
  cycle_frames(
      state, *f, [&](std::size_t i) { backend->allocate(map_frame(*f, i)); },
      [&](std::size_t i) { backend->raycast(f->K, f->T_W_C[i], kf::RaycastSettings{}, out); });
}

void BM_RaycastOpenCl(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  kf::OpenClMapBackend* backend = device_map(state, *f);
  if (!backend) return;
  kf::RaycastResult out;
  cycle_frames(
      state, *f, [&](std::size_t i) { backend->allocate(map_frame(*f, i)); },
      [&](std::size_t i) { backend->raycast(f->K, f->T_W_C[i], kf::RaycastSettings{}, out); });
}

void BM_TrackCpu(benchmark::State& state) {
  kf::CpuIcpBackend icp;
  track_stage(state, icp);
}

// state.range(0): 0 the cpu-fast knobs (interpolated lookups), 1 nearest lookups.
void BM_TrackOpenCl(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  const auto d = device(state);
  if (!d) return;
  const kf::KnobSet knobs = state.range(0) == 0
                                ? kf::knob_preset("cpu-fast").icp
                                : kf::KnobSet::parse(kf::KernelKind::kIcp, kIcpNearest);
  kf::OpenClIcpBackend icp(d, knobs, f->K.width, f->K.height);
  track_stage(state, icp);
}

#define KF_STAGE_BENCHMARK(fn) BENCHMARK(fn)->Unit(benchmark::kMillisecond)->UseRealTime()
KF_STAGE_BENCHMARK(BM_FuseCpu);
KF_STAGE_BENCHMARK(BM_FuseOpenCl);
KF_STAGE_BENCHMARK(BM_RaycastCpu);
KF_STAGE_BENCHMARK(BM_RaycastOpenCl);
KF_STAGE_BENCHMARK(BM_TrackCpu);
KF_STAGE_BENCHMARK(BM_TrackOpenCl)->ArgName("nearest")->Arg(0)->Arg(1);

}  // namespace

int main(int argc, char** argv) {
  return kf::bench::run_with_thread_limit(argc, argv);
}
