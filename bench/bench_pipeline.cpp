// End-to-end cost of the frame loop (preprocess -> track -> allocate + fuse -> ray cast) on TUM
// fr1/xyz at the paper's settings (320x240, 1 cm voxels, default PipelineConfig, CPU
// backends), frames 0..kFrames-1 decoded into memory beforehand (decoding is bench_io's). Each
// iteration runs a fresh pipeline over all frames (constructing it is not timed). Settings: do not
// modify, or results in docs/benchmarks.md stop being comparable.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/core/data_dir.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/pipeline/pipeline.hpp"
#include "thread_limited_main.hpp"

namespace {

constexpr std::size_t kFrames = 100;

struct Fr1Sequence {
  kf::PinholeIntrinsics K;
  std::vector<kf::RgbdFrame> frames;
  std::vector<std::optional<kf::Pose>> T_W_C;  // ground truth
};

const Fr1Sequence* fr1_sequence(benchmark::State& state) {
  static const std::unique_ptr<Fr1Sequence> seq = []() -> std::unique_ptr<Fr1Sequence> {
    const std::string folder = kf::shared_data_dir() + "/tum_fr1_xyz";
    if (!std::filesystem::exists(folder + "/depth.txt")) return nullptr;
    const auto input = kf::open_dataset_folder(folder);
    auto out = std::make_unique<Fr1Sequence>();
    out->K = input->intrinsics();
    for (std::size_t i = 0; i < kFrames && i < input->size(); ++i) {
      out->frames.push_back(input->load(i));
      out->T_W_C.push_back(input->ground_truth_pose(i));
    }
    return out;
  }();
  if (!seq) state.SkipWithError("TUM fr1/xyz not found under KF_DATA_DIR");
  return seq.get();
}

void run_pipeline(benchmark::State& state, kf::PoseSource poses) {
  const Fr1Sequence* seq = fr1_sequence(state);
  if (!seq) return;
  kf::PipelineConfig config;
  config.pose_source = poses;
  config.start_at_ground_truth = true;
  std::map<std::string, double> stage_median_ms;
  double wall_ms = 0, cpu_ms = 0;
  for (auto _ : state) {
    kf::Pipeline pipeline(config, seq->K, std::make_unique<kf::CpuMapBackend>(config.map),
                          std::make_unique<kf::CpuIcpBackend>());
    const std::clock_t cpu_start = std::clock();  // all threads of the process
    kf::Stopwatch watch;
    for (std::size_t i = 0; i < seq->frames.size(); ++i)
      benchmark::DoNotOptimize(pipeline.process(seq->frames[i], seq->T_W_C[i]).fused);
    const double ms = watch.elapsed_ms();
    cpu_ms += 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    wall_ms += ms;
    state.SetIterationTime(ms / 1000.0);
    for (const auto& [stage, summary] : pipeline.timings().summaries())
      stage_median_ms[stage] = summary.median_ms;
  }
  const double frames = static_cast<double>(state.iterations()) * static_cast<double>(kFrames);
  state.counters["frame_ms"] = wall_ms / frames;
  state.counters["cpu_frame_ms"] = cpu_ms / frames;
  state.counters["fps"] = 1000.0 * frames / wall_ms;
  for (const auto& [stage, ms] : stage_median_ms) state.counters[stage + "_ms"] = ms;
}

// Tracking (the default run).
void BM_PipelineTracking(benchmark::State& state) {
  run_pipeline(state, kf::PoseSource::kTracking);
}
// Ground-truth poses: the map stages alone (issue 3's `--poses gt` run).
void BM_PipelineGroundTruth(benchmark::State& state) {
  run_pipeline(state, kf::PoseSource::kGroundTruth);
}

// Time: the frame loop's wall time over all kFrames frames (counters: per frame, and CPU time
// of all threads per frame; the stage medians of the last iteration).
BENCHMARK(BM_PipelineTracking)->Unit(benchmark::kMillisecond)->UseManualTime();
BENCHMARK(BM_PipelineGroundTruth)->Unit(benchmark::kMillisecond)->UseManualTime();

}  // namespace

int main(int argc, char** argv) {
  return kf::bench::run_with_thread_limit(argc, argv);
}
