#pragma once
// The map stages behind one interface (InfiniTAM's scene reconstruction + visualisation
// engines): allocate, fuse, ray cast, or the paper's combined fuse-and-cast. The CPU backend is
// the reference oracle; the OpenCL backend keeps its buffers on the device between stages.
#include <memory>
#include <string>

#include "knobfusion/backend/kernel_report.hpp"
#include "knobfusion/backend/raycast_types.hpp"
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/map/allocation_stats.hpp"
#include "knobfusion/map/block_allocator.hpp"
#include "knobfusion/map/tsdf_map.hpp"

namespace kf {

// One depth frame as the map stages see it: depth in metres (0 = no reading, already limited
// to the sensor range), optional registered colour, and the camera pose.
struct MapFrame {
  const DepthImage* depth_m = nullptr;
  const ColorImage* color = nullptr;
  PinholeIntrinsics K;
  Pose T_W_C = Pose::Identity();
};

// Throws kf::Error when `map` holds no colour: what sample_model_colors reads.
void require_map_color(const TsdfMap& map);

class MapBackend {
 public:
  explicit MapBackend(const MapConfig& config) : map_(config), allocator_(map_) {}
  virtual ~MapBackend() = default;
  MapBackend(const MapBackend&) = delete;
  MapBackend& operator=(const MapBackend&) = delete;

  virtual std::string name() const = 0;

  // Allocates the frame's blocks and builds the visible list (on the host for every backend,
  // as in the paper); device backends then upload just the changed hash entries.
  virtual AllocationStats allocate(const MapFrame& frame);
  // Makes the visible list every allocated block in view of (K, T_W_C), without allocating:
  // ray casting a model from a pose other than the last frame's (rendering, tests).
  virtual void select_visible(const PinholeIntrinsics& K, const Pose& T_W_C);
  // Makes `slots` the visible list (a loaded map's last frame's), without allocating.
  virtual void restore_visible(std::vector<int> slots);
  // Fuses the frame into the visible blocks.
  virtual void integrate(const MapFrame& frame) = 0;
  // Casts the view (K, T_W_C) through the visible blocks.
  virtual void raycast(const PinholeIntrinsics& K, const Pose& T_W_C,
                       const RaycastSettings& settings, RaycastResult& out) = 0;
  // The paper's Combined kernel (Algorithm 1): fuses the frame into the visible blocks and, in
  // the same pass, writes the model points and normals of the frame's own view (each pixel the
  // voxel of smallest |sdf| projecting to it, one-pixel holes filled), instead of integrate()
  // followed by raycast().
  virtual void integrate_and_cast(const MapFrame& frame, RaycastResult& out) = 0;
  // The map's colour at each surface point of `model`, this backend's last raycast() or
  // integrate_and_cast() (shared/voxel_access.h's kf_read_color_interpolated), into
  // model.colors: the model's texture as seen from that view, the photometric reference of
  // `--rgb-reference model`. Throws kf::Error when the map has no colour.
  virtual void sample_model_colors(RaycastResult& model) = 0;
  // Makes map() hold the latest voxels (device backends download them; meshing needs this).
  virtual void sync_to_host() {}
  // Makes the device hold map()'s contents after they were replaced on the host (a loaded map).
  virtual void sync_to_device() {}
  // Device time of every kernel launch so far, and each built kernel's cost (empty on the CPU).
  virtual KernelReport kernel_report() { return {}; }

  TsdfMap& map() { return map_; }
  const TsdfMap& map() const { return map_; }
  const BlockAllocator& allocator() const { return allocator_; }
  BlockAllocator& allocator() { return allocator_; }

 protected:
  TsdfMap map_;
  BlockAllocator allocator_;
};

}  // namespace kf
