#pragma once
// The map stages on an OpenCL device: the hash table, voxel pool and images live in device
// buffers for the whole run; each frame uploads only the depth (and colour), the hash slots the
// host allocation changed and the visible list, and downloads the model maps ICP needs.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "knobfusion/backend/map_backend.hpp"
#include "knobfusion/backend/opencl/cl_device.hpp"
#include "knobfusion/backend/opencl/knobs/knob_set.hpp"
#include "knobfusion/backend/opencl/program_cache.hpp"
#include "knobfusion/backend/range_image.hpp"

namespace kf {

// How the Combined kernel's footprint splat post-pass runs (same depths to the bit either way):
// a work-item per pixel (GPUs), or per row with the window offsets outermost, which a CPU
// device's compiler vectorises over the row. kAuto: rows on CPU devices.
enum class SplatForm { kAuto, kPixels, kRows };

struct OpenClMapKnobs {
  KnobSet fusion{KernelKind::kFusion};
  KnobSet raycast{KernelKind::kRaycast};
  KnobSet combined{KernelKind::kCombined};
  SplatForm splat_form = SplatForm::kAuto;
};

// Device time of the last launch of each kernel (OpenCL profiling events), in ms.
using KernelTimes = std::map<std::string, double>;

class OpenClMapBackend final : public MapBackend {
 public:
  // Throws kf::Error naming the rule or device limit a knob set breaks, or the build failure.
  OpenClMapBackend(const MapConfig& config, std::shared_ptr<ClDevice> device, OpenClMapKnobs knobs,
                   int width, int height);

  std::string name() const override { return "opencl"; }
  AllocationStats allocate(const MapFrame& frame) override;
  void select_visible(const PinholeIntrinsics& K, const Pose& T_W_C) override;
  void restore_visible(std::vector<int> slots) override;
  void integrate(const MapFrame& frame) override;
  // The ray-casting knob set decides Interpolate, Refine and Minmax; `settings` gives only
  // max_depth_m.
  void raycast(const PinholeIntrinsics& K, const Pose& T_W_C, const RaycastSettings& settings,
               RaycastResult& out) override;
  void integrate_and_cast(const MapFrame& frame, RaycastResult& out) override;
  void sample_model_colors(RaycastResult& model) override;
  void sync_to_host() override;
  void sync_to_device() override { upload_map(); }
  // Uploads the host map whole (hash table and every allocated block), e.g. after
  // map().copy_from(...): parity tests and standalone kernel benchmarks start from one map.
  void upload_map();

  const KernelTimes& last_kernel_ms() const { return kernel_ms_; }
  // Every launch's time and OpenCL's figures for the built kernels ("fuse", "raycast", ...).
  KernelReport kernel_report() override;
  const OpenClMapKnobs& knobs() const { return knobs_; }
  ClDevice& device() { return *device_; }

 private:
  cl::Kernel kernel(const std::string& file, const KnobSet* knobs, const std::string& name);
  std::string build_options(const KnobSet* knobs) const;
  void upload_changes();
  void upload_visible();
  void upload_frame(const MapFrame& frame);
  // The arguments fusion.cl's fuse and combined.cl's combined share (0-9).
  void set_block_loop_args(cl::Kernel& k, const MapFrame& frame);
  void download_maps(RaycastResult& out);
  // Enqueues a kernel; its time is read by finish_stage, which every stage ends with.
  void run(cl::Kernel& k, const cl::NDRange& global, const cl::NDRange& local,
           const std::string& name);
  void finish_stage();

  std::shared_ptr<ClDevice> device_;
  OpenClMapKnobs knobs_;
  int width_, height_;
  cl::Buffer entries_, voxels_, colors_, depth_, color_image_, visible_, range_min_, range_max_,
      points_, normals_, model_colors_, keys_, combined_depth_, combined_radius_, change_slots_,
      change_values_, new_blocks_;
  std::size_t change_capacity_ = 0, new_block_capacity_ = 0;
  int num_visible_ = 0;
  cl::Buffer splat_scratch_[3];  // combined_splat_rows' front depth and sums
  bool splat_rows_ = false;
  RangeImage range_;
  KernelTimes kernel_ms_;
  std::vector<std::pair<std::string, cl::Event>> pending_;  // enqueued, not yet timed
  std::map<std::string, std::vector<double>> launches_ms_;
  std::map<std::string, std::pair<const BuiltProgram*, cl::Kernel>> kernels_;
};

}  // namespace kf
