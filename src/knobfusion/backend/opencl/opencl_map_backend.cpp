#include "knobfusion/backend/opencl/opencl_map_backend.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "knobfusion/backend/shared_conversions.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/shared/combined.h"

namespace kf {

namespace {

std::size_t round_up(std::size_t n, std::size_t multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

void require_valid(const KnobSet& set, const DeviceLimits& limits, int width, int height) {
  validate_knob_set(set);
  if (const auto objection = device_objection(set, limits, width, height))
    throw Error(
        fmt::format("knob set {} cannot run on this device: {}", set.to_string(), *objection));
}

// Global and local sizes of the block-loop kernels (fusion.cl's launch table).
std::pair<cl::NDRange, cl::NDRange> block_loop_geometry(const KnobSet& k, std::size_t blocks) {
  const int entry = k.get("entryid_loop"), xyz = k.get("xyz_loop");
  if (entry == 0)
    return xyz ? std::pair{cl::NDRange(512), cl::NDRange(512)}
               : std::pair{cl::NDRange(1), cl::NDRange(1)};
  if (entry == 1) {
    const auto wi = static_cast<std::size_t>(k.get("entryid_num_wi"));
    return {cl::NDRange(round_up(blocks, wi)), cl::NDRange(wi)};
  }
  return xyz ? std::pair{cl::NDRange(blocks * 512), cl::NDRange(512)}
             : std::pair{cl::NDRange(blocks), cl::NDRange(1)};
}

}  // namespace

OpenClMapBackend::OpenClMapBackend(const MapConfig& config, std::shared_ptr<ClDevice> device,
                                   OpenClMapKnobs knobs, int width, int height)
    : MapBackend(config),
      device_(std::move(device)),
      knobs_(std::move(knobs)),
      width_(width),
      height_(height) {
  const DeviceLimits& limits = device_->limits();
  require_valid(knobs_.fusion, limits, width, height);
  require_valid(knobs_.raycast, limits, width, height);
  require_valid(knobs_.combined, limits, width, height);
  try {
    cl::Context& ctx = device_->context();
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    entries_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(kf_hash_entry) * map_.entry_count());
    voxels_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, config.voxel_pool_bytes());
    colors_ = cl::Buffer(
        ctx, CL_MEM_READ_WRITE,
        config.with_color ? sizeof(kf_voxel_rgb) * KF_BLOCK_VOXELS * config.num_blocks : 4);
    depth_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(float) * pixels);
    color_image_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, 3 * pixels);
    visible_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(int) * std::max(config.num_blocks, 1));
    const std::size_t tiles = static_cast<std::size_t>((width + kRangeTile - 1) / kRangeTile) *
                              ((height + kRangeTile - 1) / kRangeTile);
    range_min_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(float) * tiles);
    range_max_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, sizeof(float) * tiles);
    points_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(cl_float4) * pixels);
    normals_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(cl_float4) * pixels);
    model_colors_ =
        cl::Buffer(ctx, CL_MEM_READ_WRITE, config.with_color ? sizeof(cl_float4) * pixels : 16);
    keys_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(cl_ulong) * pixels);
    combined_depth_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(float) * pixels);
    combined_radius_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(float) * pixels);
    splat_rows_ = knobs_.splat_form == SplatForm::kRows ||
                  (knobs_.splat_form == SplatForm::kAuto && device_->info().type == "cpu");
    // The row form's front depth and sums, a float each per pixel.
    for (cl::Buffer& b : splat_scratch_)
      b = cl::Buffer(ctx, CL_MEM_READ_WRITE, sizeof(float) * (splat_rows_ ? pixels : 1));
    device_->queue().enqueueWriteBuffer(entries_, CL_TRUE, 0,
                                        sizeof(kf_hash_entry) * map_.entry_count(), map_.entries());
  } catch (const cl::Error& e) {
    throw_cl_error(e, "allocating the device map");
  }
  map_.take_changes();  // the table just uploaded is the baseline
}

std::string OpenClMapBackend::build_options(const KnobSet* knobs) const {
  std::string options = fmt::format(
      "-cl-fp32-correctly-rounded-divide-sqrt -DKF_WIDTH={} -DKF_HEIGHT={} -DKF_WITH_COLOR={} ",
      width_, height_, map_.config().with_color ? 1 : 0);
  if (knobs != nullptr) options += knobs->cl_defines(device_->limits().is_intel_fpga);
  return options;
}

cl::Kernel OpenClMapBackend::kernel(const std::string& file, const KnobSet* knobs,
                                    const std::string& name) {
  const std::string key = file + "/" + name;
  if (auto it = kernels_.find(key); it != kernels_.end()) return it->second.second;
  const BuiltProgram& program = device_->programs().get(file, build_options(knobs));
  try {
    cl::Kernel k(program.program, name.c_str());
    kernels_[key] = {&program, k};
    return k;
  } catch (const cl::Error& e) {
    throw_cl_error(e, "creating kernel " + name);
  }
}

void OpenClMapBackend::run(cl::Kernel& k, const cl::NDRange& global, const cl::NDRange& local,
                           const std::string& name) {
  try {
    cl::Event event;
    device_->queue().enqueueNDRangeKernel(k, cl::NullRange, global, local, nullptr, &event);
    pending_.emplace_back(name, event);
  } catch (const cl::Error& e) {
    throw_cl_error(e, "running kernel " + name);
  }
}

// Kernels are not waited for one by one (each wait is a round trip to the device's threads
// between kernels that the in-order queue serialises anyway): a stage ends here, and only then
// are its kernels' profiled times read.
void OpenClMapBackend::finish_stage() {
  device_->queue().finish();
  for (auto& [name, event] : pending_) {
    const double ms = static_cast<double>(event.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                          event.getProfilingInfo<CL_PROFILING_COMMAND_START>()) /
                      1e6;
    kernel_ms_[name] = ms;
    launches_ms_[name].push_back(ms);
  }
  pending_.clear();
}

void OpenClMapBackend::upload_changes() {
  TsdfMap::Changes changes = map_.take_changes();
  cl::CommandQueue& q = device_->queue();
  std::vector<kf_hash_entry> values;  // read by a non-blocking write: lives to finish_stage
  if (changes.reset) {
    q.enqueueWriteBuffer(entries_, CL_TRUE, 0, sizeof(kf_hash_entry) * map_.entry_count(),
                         map_.entries());
  } else if (!changes.slots.empty()) {
    std::sort(changes.slots.begin(), changes.slots.end());
    changes.slots.erase(std::unique(changes.slots.begin(), changes.slots.end()),
                        changes.slots.end());
    values.reserve(changes.slots.size());
    for (int slot : changes.slots) values.push_back(map_.entries()[slot]);
    if (changes.slots.size() > change_capacity_) {
      change_capacity_ = std::max(changes.slots.size(), 2 * change_capacity_);
      change_slots_ =
          cl::Buffer(device_->context(), CL_MEM_READ_ONLY, sizeof(int) * change_capacity_);
      change_values_ = cl::Buffer(device_->context(), CL_MEM_READ_ONLY,
                                  sizeof(kf_hash_entry) * change_capacity_);
    }
    q.enqueueWriteBuffer(change_slots_, CL_FALSE, 0, sizeof(int) * changes.slots.size(),
                         changes.slots.data());
    q.enqueueWriteBuffer(change_values_, CL_FALSE, 0, sizeof(kf_hash_entry) * values.size(),
                         values.data());
    cl::Kernel k = kernel("map_support.cl", nullptr, "scatter_entries");
    k.setArg(0, entries_);
    k.setArg(1, change_slots_);
    k.setArg(2, change_values_);
    k.setArg(3, static_cast<int>(values.size()));
    run(k, cl::NDRange(round_up(values.size(), 64)), cl::NullRange, "scatter_entries");
  }
  if (!changes.new_blocks.empty()) {
    if (changes.new_blocks.size() > new_block_capacity_) {
      new_block_capacity_ = std::max(changes.new_blocks.size(), 2 * new_block_capacity_);
      new_blocks_ =
          cl::Buffer(device_->context(), CL_MEM_READ_ONLY, sizeof(int) * new_block_capacity_);
    }
    q.enqueueWriteBuffer(new_blocks_, CL_FALSE, 0, sizeof(int) * changes.new_blocks.size(),
                         changes.new_blocks.data());
    cl::Kernel k = kernel("map_support.cl", nullptr, "init_blocks");
    k.setArg(0, voxels_);
    k.setArg(1, colors_);
    k.setArg(2, new_blocks_);
    k.setArg(3, static_cast<int>(changes.new_blocks.size()));
    k.setArg(4, map_.config().with_color ? 1 : 0);
    run(k, cl::NDRange(changes.new_blocks.size() * KF_BLOCK_VOXELS), cl::NullRange, "init_blocks");
  }
  finish_stage();  // the writes above read `changes` and `values`, which end here
}

void OpenClMapBackend::upload_visible() {
  const std::vector<int>& visible = allocator_.visible_slots();
  num_visible_ = static_cast<int>(visible.size());
  if (!visible.empty())
    device_->queue().enqueueWriteBuffer(visible_, CL_TRUE, 0, sizeof(int) * visible.size(),
                                        visible.data());
}

AllocationStats OpenClMapBackend::allocate(const MapFrame& frame) {
  const AllocationStats stats = MapBackend::allocate(frame);
  try {
    upload_changes();
    upload_visible();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "uploading the allocation");
  }
  return stats;
}

void OpenClMapBackend::select_visible(const PinholeIntrinsics& K, const Pose& T_W_C) {
  MapBackend::select_visible(K, T_W_C);
  try {
    upload_visible();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "uploading the visible list");
  }
}

void OpenClMapBackend::restore_visible(std::vector<int> slots) {
  MapBackend::restore_visible(std::move(slots));
  try {
    upload_visible();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "uploading the visible list");
  }
}

void OpenClMapBackend::upload_frame(const MapFrame& frame) {
  if (frame.depth_m->width() != width_ || frame.depth_m->height() != height_)
    throw Error(fmt::format("OpenCL backend built for {}x{} images got {}x{}", width_, height_,
                            frame.depth_m->width(), frame.depth_m->height()));
  cl::CommandQueue& q = device_->queue();
  q.enqueueWriteBuffer(depth_, CL_FALSE, 0, sizeof(float) * frame.depth_m->size(),
                       frame.depth_m->data());
  if (frame.color != nullptr && map_.config().with_color)
    q.enqueueWriteBuffer(color_image_, CL_FALSE, 0, 3 * frame.color->size(), frame.color->data());
}

void OpenClMapBackend::set_block_loop_args(cl::Kernel& k, const MapFrame& frame) {
  k.setArg(0, depth_);
  k.setArg(1, visible_);
  k.setArg(2, num_visible_);
  k.setArg(3, entries_);
  k.setArg(4, voxels_);
  k.setArg(5, to_kf_intrinsics(frame.K));
  k.setArg(6, to_kf_pose(frame.T_W_C.inverse()));
  k.setArg(7, map_.params());
  k.setArg(8, color_image_);
  k.setArg(9, colors_);
}

void OpenClMapBackend::integrate(const MapFrame& frame) {
  if (num_visible_ == 0) return;
  try {
    upload_frame(frame);
    cl::Kernel k = kernel("fusion.cl", &knobs_.fusion, "fuse");
    set_block_loop_args(k, frame);
    const auto [global, local] =
        block_loop_geometry(knobs_.fusion, static_cast<std::size_t>(num_visible_));
    run(k, global, local, "fuse");
    finish_stage();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "Depth Fusion");
  }
}

void OpenClMapBackend::download_maps(RaycastResult& out) {
  cl::Kernel n = kernel("map_support.cl", nullptr, "point_normals");
  n.setArg(0, points_);
  n.setArg(1, normals_);
  n.setArg(2, width_);
  n.setArg(3, height_);
  run(n, cl::NDRange(round_up(width_, 8), round_up(height_, 8)), cl::NDRange(8, 8),
      "point_normals");
  out.points_W.resize(width_, height_);
  out.normals_W.resize(width_, height_);
  cl::CommandQueue& q = device_->queue();
  q.enqueueReadBuffer(points_, CL_FALSE, 0, sizeof(Float4) * out.points_W.size(),
                      out.points_W.data());
  q.enqueueReadBuffer(normals_, CL_FALSE, 0, sizeof(Float4) * out.normals_W.size(),
                      out.normals_W.data());
  finish_stage();
}

void OpenClMapBackend::raycast(const PinholeIntrinsics& K, const Pose& T_W_C,
                               const RaycastSettings& settings, RaycastResult& out) {
  if (K.width != width_ || K.height != height_)
    throw Error(fmt::format("OpenCL backend built for {}x{} views got {}x{}", width_, height_,
                            K.width, K.height));
  build_range_image(map_, allocator_.visible_slots(), K, T_W_C, 0.05f, range_);
  try {
    cl::CommandQueue& q = device_->queue();
    q.enqueueWriteBuffer(range_min_, CL_FALSE, 0, sizeof(float) * range_.min_z_m.size(),
                         range_.min_z_m.data());
    q.enqueueWriteBuffer(range_max_, CL_FALSE, 0, sizeof(float) * range_.max_z_m.size(),
                         range_.max_z_m.data());
    cl::Kernel k = kernel("raycast.cl", &knobs_.raycast, "raycast");
    k.setArg(0, entries_);
    k.setArg(1, voxels_);
    k.setArg(2, map_.params());
    k.setArg(3, to_kf_pose(T_W_C));
    k.setArg(4, to_kf_intrinsics(K));
    k.setArg(5, range_min_);
    k.setArg(6, range_max_);
    k.setArg(7, range_.tiles_x);
    k.setArg(8, settings.max_depth_m);
    k.setArg(9, points_);
    if (knobs_.raycast.get("use_wi")) {
      // ray_vector rays of a row per work-item
      const int per_item = knobs_.raycast.get("ray_vector");
      run(k, cl::NDRange(round_up((width_ + per_item - 1) / per_item, 8), round_up(height_, 8)),
          cl::NDRange(8, 8), "raycast");
    } else {
      run(k, cl::NDRange(1), cl::NDRange(1), "raycast");
    }
    out.K = K;
    out.T_W_C = T_W_C;
    download_maps(out);
  } catch (const cl::Error& e) {
    throw_cl_error(e, "Ray Casting");
  }
}

void OpenClMapBackend::sample_model_colors(RaycastResult& model) {
  require_map_color(map_);
  if (model.points_W.width() != width_ || model.points_W.height() != height_)
    throw Error(fmt::format("OpenCL backend built for {}x{} views got a {}x{} model", width_,
                            height_, model.points_W.width(), model.points_W.height()));
  try {
    // points_ still holds the last cast's points (the model passed in is their download).
    cl::Kernel k = kernel("map_support.cl", nullptr, "model_colors");
    k.setArg(0, entries_);
    k.setArg(1, colors_);
    k.setArg(2, map_.params());
    k.setArg(3, points_);
    k.setArg(4, model_colors_);
    k.setArg(5, width_);
    k.setArg(6, height_);
    run(k, cl::NDRange(round_up(width_, 8), round_up(height_, 8)), cl::NDRange(8, 8),
        "model_colors");
    // Image::resize refills: only a model of another size gets a fresh buffer.
    if (model.colors.width() != width_ || model.colors.height() != height_)
      model.colors.resize(width_, height_);
    device_->queue().enqueueReadBuffer(model_colors_, CL_FALSE, 0,
                                       sizeof(Float4) * model.colors.size(), model.colors.data());
    finish_stage();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "Model colours");
  }
}

void OpenClMapBackend::integrate_and_cast(const MapFrame& frame, RaycastResult& out) {
  try {
    upload_frame(frame);
    cl::CommandQueue& q = device_->queue();
    const std::size_t pixels = static_cast<std::size_t>(width_) * height_;
    q.enqueueFillBuffer(keys_, static_cast<cl_ulong>(KF_COMBINED_NO_KEY), 0,
                        sizeof(cl_ulong) * pixels);
    const kf_pose T_C_W = to_kf_pose(frame.T_W_C.inverse()), T_W_C = to_kf_pose(frame.T_W_C);
    if (num_visible_ > 0) {
      cl::Kernel k = kernel("combined.cl", &knobs_.combined, "combined");
      set_block_loop_args(k, frame);
      k.setArg(10, keys_);
      const auto [global, local] =
          block_loop_geometry(knobs_.combined, static_cast<std::size_t>(num_visible_));
      run(k, global, local, "combined");
    }
    const cl::NDRange image(round_up(width_, 8), round_up(height_, 8)), tile(8, 8);
    cl::Kernel resolve = kernel("combined.cl", &knobs_.combined, "combined_resolve");
    resolve.setArg(0, keys_);
    resolve.setArg(1, entries_);
    resolve.setArg(2, voxels_);
    resolve.setArg(3, map_.params());
    resolve.setArg(4, T_C_W);
    resolve.setArg(5, T_W_C);
    resolve.setArg(6, width_);
    resolve.setArg(7, height_);
    resolve.setArg(8, normals_);  // scratch: the unfilled points
    run(resolve, image, tile, "combined_resolve");
    const int splat_radius = map_.config().combined_splat_radius_px;
    if (splat_radius > 0) {
      cl::Kernel depths = kernel("combined.cl", &knobs_.combined, "combined_depths");
      depths.setArg(0, normals_);
      depths.setArg(1, T_C_W);
      depths.setArg(2, width_);
      depths.setArg(3, height_);
      depths.setArg(4, static_cast<float>(frame.K.fx));
      depths.setArg(5, map_.params().voxel_size_m);
      depths.setArg(6, splat_radius);
      depths.setArg(7, combined_depth_);
      depths.setArg(8, combined_radius_);
      run(depths, image, tile, "combined_depths");
      cl::Kernel splat = kernel("combined.cl", &knobs_.combined,
                                splat_rows_ ? "combined_splat_rows" : "combined_splat");
      splat.setArg(0, combined_depth_);
      splat.setArg(1, combined_radius_);
      splat.setArg(2, to_kf_intrinsics(frame.K));
      splat.setArg(3, map_.params());
      splat.setArg(4, splat_radius);
      splat.setArg(5, T_W_C);
      if (splat_rows_) {
        for (int i = 0; i < 3; ++i) splat.setArg(6 + i, splat_scratch_[i]);
        splat.setArg(9, points_);
        run(splat, cl::NDRange(round_up(height_, 8)), cl::NDRange(8), "combined_splat_rows");
      } else {
        splat.setArg(6, points_);
        run(splat, image, tile, "combined_splat");
      }
    } else {
      cl::Kernel fill = kernel("combined.cl", &knobs_.combined, "combined_fill");
      fill.setArg(0, normals_);
      fill.setArg(1, points_);
      fill.setArg(2, width_);
      fill.setArg(3, height_);
      run(fill, image, tile, "combined_fill");
    }
    out.K = frame.K;
    out.T_W_C = frame.T_W_C;
    download_maps(out);
  } catch (const cl::Error& e) {
    throw_cl_error(e, "the Combined kernel");
  }
}

void OpenClMapBackend::sync_to_host() {
  const std::size_t blocks = static_cast<std::size_t>(map_.allocated_blocks());
  if (blocks == 0) return;
  try {
    cl::CommandQueue& q = device_->queue();
    q.enqueueReadBuffer(voxels_, CL_FALSE, 0, sizeof(kf_voxel) * KF_BLOCK_VOXELS * blocks,
                        map_.voxels());
    if (map_.config().with_color)
      q.enqueueReadBuffer(colors_, CL_FALSE, 0, sizeof(kf_voxel_rgb) * KF_BLOCK_VOXELS * blocks,
                          map_.colors());
    q.finish();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "downloading the voxel pool");
  }
}

void OpenClMapBackend::upload_map() {
  try {
    cl::CommandQueue& q = device_->queue();
    q.enqueueWriteBuffer(entries_, CL_FALSE, 0, sizeof(kf_hash_entry) * map_.entry_count(),
                         map_.entries());
    const std::size_t blocks = static_cast<std::size_t>(map_.allocated_blocks());
    if (blocks > 0) {
      q.enqueueWriteBuffer(voxels_, CL_FALSE, 0, sizeof(kf_voxel) * KF_BLOCK_VOXELS * blocks,
                           map_.voxels());
      if (map_.config().with_color)
        q.enqueueWriteBuffer(colors_, CL_FALSE, 0, sizeof(kf_voxel_rgb) * KF_BLOCK_VOXELS * blocks,
                             map_.colors());
    }
    q.finish();
  } catch (const cl::Error& e) {
    throw_cl_error(e, "uploading the map");
  }
  map_.take_changes();
}

KernelReport OpenClMapBackend::kernel_report() {
  KernelReport out;
  for (auto& [key, built] : kernels_) {
    const std::string name = key.substr(key.find('/') + 1);
    out[name].cost = kernel_cost(built.second, device_->device(), *built.first);
  }
  for (const auto& [name, ms] : launches_ms_) out[name].launch_ms = ms;
  return out;
}

}  // namespace kf
