// Per-frame load time of TUM fr1/xyz at the paper's 320x240 (PNG decode + 2x downscale, and
// with colour: + JPEG decode + downscale), cycling through all 798 frames so that every
// iteration decodes a different file (the files stay in the OS page cache after the first
// pass: this measures decoding, not the disk). Settings: do not modify, or results in
// docs/benchmarks.md stop being comparable.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "knobfusion/core/data_dir.hpp"
#include "knobfusion/io/file_bytes.hpp"
#include "knobfusion/io/frame_prefetcher.hpp"
#include "knobfusion/io/image_io.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/io/png_gray16_fast.hpp"

namespace {

std::unique_ptr<kf::Sequence> open_fr1_xyz(benchmark::State& state, bool load_color,
                                           bool half_resolution = true) {
  const std::string folder = kf::shared_data_dir() + "/tum_fr1_xyz";
  if (!std::filesystem::exists(folder + "/depth.txt")) {
    state.SkipWithError(("TUM fr1/xyz not found at " + folder + " (set KF_DATA_DIR)").c_str());
    return nullptr;
  }
  kf::DatasetOptions options;
  options.load_color = load_color;
  options.half_resolution = half_resolution;
  return kf::open_dataset_folder(folder, options);
}

void load_frames(benchmark::State& state, bool load_color, bool half_resolution) {
  const auto seq = open_fr1_xyz(state, load_color, half_resolution);
  if (!seq) return;
  std::size_t i = 0;
  for (auto _ : state) {
    kf::RgbdFrame frame = seq->load(i);
    benchmark::DoNotOptimize(frame.depth_m.data());
    i = (i + 1) % seq->size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_LoadDepth320(benchmark::State& state) {
  load_frames(state, false, true);
}
void BM_LoadDepthColor320(benchmark::State& state) {
  load_frames(state, true, true);
}
void BM_LoadDepth640(benchmark::State& state) {
  load_frames(state, false, false);
}

// Decode only (no conversion to metres, no downscale): the floor of BM_LoadDepth320.
void BM_DecodeDepthPng(benchmark::State& state) {
  const auto seq = open_fr1_xyz(state, false);
  if (!seq) return;
  const std::string path = seq->load(0).source;
  for (auto _ : state) {
    kf::Depth16Image raw = kf::read_png_gray16(path);
    benchmark::DoNotOptimize(raw.data());
  }
}

// The two decoders of read_png_gray16 on the same file's bytes in memory: the libdeflate fast
// path and libpng (with zlib), which it falls back to.
void decode_from_memory(benchmark::State& state, bool fast) {
  const auto seq = open_fr1_xyz(state, false);
  if (!seq) return;
  const std::string path = seq->load(0).source;
  const std::vector<unsigned char> bytes = kf::read_file_bytes(path);
  kf::Depth16Image raw;
  for (auto _ : state) {
    if (fast) {
      if (!kf::decode_png_gray16_fast(bytes, raw)) state.SkipWithError("fast path declined");
    } else {
      raw = kf::decode_png_gray16_with_libpng(path, bytes);
    }
    benchmark::DoNotOptimize(raw.data());
  }
}
void BM_DecodeDepthPngFastPath(benchmark::State& state) {
  decode_from_memory(state, true);
}
void BM_DecodeDepthPngLibpng(benchmark::State& state) {
  decode_from_memory(state, false);
}

// 60 frames through FramePrefetcher (one loader thread ahead of a consumer doing nothing);
// wall time, since the work happens on the loader thread.
void BM_PrefetchDepthColor320(benchmark::State& state) {
  const auto seq = open_fr1_xyz(state, true);
  if (!seq) return;
  for (auto _ : state) {
    kf::FramePrefetcher prefetcher(*seq, 8, 0, 60);
    while (auto frame = prefetcher.next()) benchmark::DoNotOptimize(frame->depth_m.data());
  }
  state.SetItemsProcessed(state.iterations() * 60);
}

BENCHMARK(BM_LoadDepth320)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadDepthColor320)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadDepth640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeDepthPng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeDepthPngFastPath)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeDepthPngLibpng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrefetchDepthColor320)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
