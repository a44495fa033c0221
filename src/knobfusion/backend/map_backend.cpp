#include "knobfusion/backend/map_backend.hpp"

#include "knobfusion/core/error.hpp"

namespace kf {

void require_map_color(const TsdfMap& map) {
  if (map.colors() == nullptr)
    throw Error("the model's colour was asked for, but the map holds no colour (--color)");
}

AllocationStats MapBackend::allocate(const MapFrame& frame) {
  return allocator_.allocate(map_, *frame.depth_m, frame.K, frame.T_W_C);
}

void MapBackend::select_visible(const PinholeIntrinsics& K, const Pose& T_W_C) {
  allocator_.find_visible(map_, K, T_W_C);
}

void MapBackend::restore_visible(std::vector<int> slots) {
  allocator_.restore_visible(std::move(slots));
}

}  // namespace kf
