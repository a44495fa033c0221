#pragma once
// The reference backend: multithreaded (TBB) loops over the per-element functions of shared/.
#include <tbb/enumerable_thread_specific.h>

#include <cstdint>
#include <vector>

#include "knobfusion/backend/cpu/cpu_block_index.hpp"
#include "knobfusion/backend/map_backend.hpp"
#include "knobfusion/backend/range_image.hpp"

namespace kf {

// The Combined kernel's per-frame buffers, kept between frames (fresh megabytes every frame
// cost page faults).
struct CpuCombinedScratch {
  std::vector<std::uint64_t> keys;  // per pixel: the selected voxel's key (shared/combined.h)
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> thread_keys;
  Image<Float4> resolved;               // the selected points, before the post-pass
  Image<float> z_map, r_map, splatted;  // the splat's depth and radius maps, its result
};

class CpuMapBackend final : public MapBackend {
 public:
  explicit CpuMapBackend(const MapConfig& config) : MapBackend(config) {}

  std::string name() const override { return "cpu"; }
  void integrate(const MapFrame& frame) override;
  void raycast(const PinholeIntrinsics& K, const Pose& T_W_C, const RaycastSettings& settings,
               RaycastResult& out) override;
  void integrate_and_cast(const MapFrame& frame, RaycastResult& out) override;
  void sample_model_colors(RaycastResult& model) override;

  const RangeImage& last_range_image() const { return range_; }

 private:
  RangeImage range_;
  CpuCombinedScratch combined_;
  CpuBlockIndex index_;  // the map's blocks in a cache-sized table, for the ray march
};

// The loops themselves, exposed for tests and benchmarks.
void cpu_integrate_blocks(TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame);
// The same, also leaving in `keys` each pixel's Combined selection key (shared/combined.h);
// `thread_keys` are the threads' own (reused across calls).
void cpu_integrate_blocks_with_keys(
    TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame,
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>>& thread_keys,
    std::vector<std::uint64_t>& keys);
// Combined fuse + cast, its buffers in `scratch` (reused across calls).
void cpu_fuse_and_project(TsdfMap& map, const std::vector<int>& slots, const MapFrame& frame,
                          CpuCombinedScratch& scratch, RaycastResult& out);
// The Combined kernel's footprint splat (kf_combined_splat_depth) of a camera-depth map of
// selected points (0 = none) into `out`, every pixel, to the bit of the shared function.
void cpu_splat_depths(const Image<float>& z_map, float fx, float voxel_m, float mu_m, int radius,
                      Image<float>& out);
void cpu_splat_depths(const Image<float>& z_map, float fx, float voxel_m, float mu_m, int radius,
                      Image<float>& out, Image<float>& r_map);
// kf_read_color_interpolated at every surface point of model.points_W, into model.colors; the
// blocks are looked up in `index` (map's, synced).
void cpu_sample_model_colors(const TsdfMap& map, const CpuBlockIndex& index, RaycastResult& model);
void cpu_cast_rays(const TsdfMap& map, const CpuBlockIndex& index, const RangeImage& range,
                   const PinholeIntrinsics& K, const Pose& T_W_C, const RaycastSettings& settings,
                   RaycastResult& out);
// The same with an index built for the call (tests; a backend keeps its index up to date).
void cpu_cast_rays(const TsdfMap& map, const RangeImage& range, const PinholeIntrinsics& K,
                   const Pose& T_W_C, const RaycastSettings& settings, RaycastResult& out);

}  // namespace kf
