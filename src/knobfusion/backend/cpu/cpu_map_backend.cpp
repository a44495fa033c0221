#include "knobfusion/backend/cpu/cpu_map_backend.hpp"

#include "knobfusion/backend/point_map_normals.hpp"

namespace kf {

void CpuMapBackend::integrate(const MapFrame& frame) {
  cpu_integrate_blocks(map_, allocator_.visible_slots(), frame);
}

void CpuMapBackend::raycast(const PinholeIntrinsics& K, const Pose& T_W_C,
                            const RaycastSettings& settings, RaycastResult& out) {
  index_.sync(map_);
  build_range_image(map_, allocator_.visible_slots(), K, T_W_C, 0.05f, range_);
  cpu_cast_rays(map_, index_, range_, K, T_W_C, settings, out);
  compute_point_map_normals(out);
}

void CpuMapBackend::integrate_and_cast(const MapFrame& frame, RaycastResult& out) {
  cpu_fuse_and_project(map_, allocator_.visible_slots(), frame, combined_, out);
  compute_point_map_normals(out);
}

void CpuMapBackend::sample_model_colors(RaycastResult& model) {
  index_.sync(map_);
  cpu_sample_model_colors(map_, index_, model);
}

}  // namespace kf
