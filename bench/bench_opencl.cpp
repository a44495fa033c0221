// The OpenCL kernels against the CPU backend, stage by stage, in one process on the frozen
// fr1/xyz input of bench_map (fr1_fixture.hpp): each OpenCL benchmark builds its own map on the
// device from the same frames, then times the stage as the pipeline runs it (uploads, kernels,
// read-backs). The CPU figures of the same run make the ratio docs/benchmarks.md reports.
// Backends as the pipeline makes them (make_map_backend, make_icp_backend): the CPU, or PoCL
// with the cpu-fast preset; for ICP also the fastest design with nearest lookups.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "fr1_fixture.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/pipeline/backend_factory.hpp"
#include "thread_limited_main.hpp"

namespace {

using kf::bench::fr1_frames;
using kf::bench::Fr1Frames;

// ICP with nearest model lookups (docs/benchmarks.md: the fastest ICP design on PoCL).
constexpr const char* kIcpNearest =
    "point_interpolation=0,normal_interpolation=0,nabla_unroll=0,hessian_unroll=0,branch=0,"
    "nabla_sumtype=unrolled,hessian_sumtype=unrolled,shift_register=2,flatten_loop=1,use_wi=1,"
    "wg_size=32,pixel_vector=16";

// The pipeline's own choice of backends: the CPU, or PoCL (the first OpenCL device) with the
// cpu-fast preset, `icp_knobs` on top; `nearest`: ICP with nearest model lookups (the settings
// the algorithm knobs of kIcpNearest follow).
// The benchmarks' devices (every backend of the process on PoCL shares one context).
kf::DeviceRegistry& devices() {
  static kf::DeviceRegistry registry;
  return registry;
}

kf::PipelineConfig config_for(bool opencl, const std::string& icp_knobs = "",
                              bool nearest = false) {
  kf::PipelineConfig c;
  if (opencl) {
    c.backend.map = c.backend.icp = "opencl";
    c.backend.preset = "cpu-fast";
    c.backend.knobs.icp = icp_knobs;
  }
  if (nearest) c.icp.interpolate_points = c.icp.interpolate_normals = false;
  return c;
}

// A map backend with every frame fused, built once per process for each of CPU and OpenCL;
// null (the benchmark skipped) when it cannot be made, e.g. without an OpenCL device.
kf::MapBackend* built_map(benchmark::State& state, const Fr1Frames& f, bool opencl) {
  static std::unique_ptr<kf::MapBackend> backends[2];
  std::unique_ptr<kf::MapBackend>& backend = backends[opencl ? 1 : 0];
  if (!backend) {
    try {
      backend = kf::make_map_backend(config_for(opencl), devices(), f.K.width, f.K.height);
    } catch (const kf::Error& e) {
      state.SkipWithError(e.what());
      return nullptr;
    }
    kf::bench::fuse_all(*backend, f);
  }
  return backend.get();
}

// state.range(0): 0 the CPU backend, 1 OpenCL.
void BM_Fuse(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  if (kf::MapBackend* backend = built_map(state, *f, state.range(0) == 1))
    kf::bench::fuse_stage(state, *f, *backend);
}

// Interpolated and refined on both (cpu-fast's ray-casting knobs; the CPU's defaults).
void BM_Raycast(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  if (kf::MapBackend* backend = built_map(state, *f, state.range(0) == 1))
    kf::bench::raycast_stage(state, *f, *backend, kf::RaycastSettings{});
}

// state.range(0): 0 the CPU backend, 1 OpenCL with cpu-fast (interpolated lookups), 2 OpenCL
// with nearest lookups.
void BM_Track(benchmark::State& state) {
  const Fr1Frames* f = fr1_frames(state);
  if (!f) return;
  std::unique_ptr<kf::IcpBackend> icp;
  try {
    const bool nearest = state.range(0) == 2;
    icp = kf::make_icp_backend(config_for(state.range(0) > 0, nearest ? kIcpNearest : "", nearest),
                               devices(), f->K.width, f->K.height);
  } catch (const kf::Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  kf::bench::track_stage(state, *icp);
}

#define KF_STAGE_BENCHMARK(fn) BENCHMARK(fn)->Unit(benchmark::kMillisecond)->UseRealTime()
KF_STAGE_BENCHMARK(BM_Fuse)->ArgName("opencl")->Arg(0)->Arg(1);
KF_STAGE_BENCHMARK(BM_Raycast)->ArgName("opencl")->Arg(0)->Arg(1);
KF_STAGE_BENCHMARK(BM_Track)->ArgName("backend")->Arg(0)->Arg(1)->Arg(2);

}  // namespace

int main(int argc, char** argv) {
  return kf::bench::run_with_thread_limit(argc, argv);
}
