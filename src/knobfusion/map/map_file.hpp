#pragma once
// The TSDF map on disk (docs/map_format.md): a versioned header, the hash table, the voxel
// blocks in use (and their colours), and a CRC-32 of it all, so that a run can be saved and
// another go on fusing and tracking from it.
#include <cstdint>
#include <string>
#include <vector>

#include "knobfusion/core/pose.hpp"
#include "knobfusion/map/tsdf_map.hpp"

namespace kf {

inline constexpr std::uint32_t kMapFileVersion = 1;

// What a map file keeps besides the map: where the camera was when it was saved.
struct MapFileState {
  Pose T_W_C = Pose::Identity();   // the last pose fused
  double timestamp_s = 0;          // of that frame
  std::uint64_t frames = 0;        // frames the run had processed
  std::vector<int> visible_slots;  // the last frame's visible blocks (hash slots)
};

// Writes to a temporary file beside `path`, then renames it into place: a crash mid-write
// never leaves a broken map under the real name. Throws InputError naming the file.
void save_map(const std::string& path, const TsdfMap& map, const MapFileState& state);

// Reads a map file into `map`, whose configuration must match the file's (every mismatch is
// named with the setting to change). Throws InputError naming the file and what is wrong
// (not a map file, a newer version, truncated, corrupt, another configuration); `map` is left
// untouched unless the whole file was valid.
MapFileState load_map(const std::string& path, TsdfMap& map);

// Every check of load_map against a map of configuration `config`, without loading it (a
// server refuses a bad --load-map at start, before its map exists). Returns the saved state.
MapFileState check_map_file(const std::string& path, const MapConfig& config);

}  // namespace kf
