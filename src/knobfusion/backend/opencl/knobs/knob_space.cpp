#include "knobfusion/backend/opencl/knobs/knob_space.hpp"

#include <fmt/format.h>

#include "knobfusion/backend/opencl/knobs/knob_set.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

// Loop forms shared by the block-loop kernels (Depth Fusion, Combined).
constexpr int kLoop = 0, kWorkItems = 1, kWorkGroup = 2;

KnobSpace make_fusion() {
  KnobSpace s{KernelKind::kFusion, {}, {}};
  s.knobs = {
      {"simd", "SIMD", "knob_simd", {1, 2, 4}, 1, {}, "num_simd_work_items (FPGA attribute)", true},
      {"compute_units",
       "ComputeUnits",
       "knob_compute_units",
       {1, 2},
       1,
       {},
       "num_compute_units (FPGA attribute)",
       true},
      {"xyz_loop",
       "XyzLoop",
       "knob_xyz_loop",
       {0, 1},
       1,
       {"loop", "wi"},
       "the 512 voxels of a block: a loop, or work-items"},
      {"entryid_loop",
       "EntryIdLoop",
       "knob_entryid_loop",
       {0, 1, 2},
       2,
       {"loop", "wi", "wg"},
       "the visible blocks: a loop in one work-item, a work-item each, or a work-group each"},
      {"entryid_num_wi",
       "EntryIdNumWI",
       "knob_entryid_num_wi",
       {16, 32, 64, 128, 256},
       64,
       {},
       "work-group size when blocks are work-items"},
      {"hardcode_size",
       "HardcodeSize",
       "knob_hardcode_size",
       {0, 1},
       0,
       {},
       "image size as a compile-time constant"},
      {"cache_voxels",
       "CacheVoxels",
       "knob_cache_voxels",
       {0, 1, 2},
       0,
       {},
       "0 update in global memory; 1 copy the block to a local/private array and back; 2 separate "
       "in/out arrays"},
      {"xyz_loop_flat",
       "XyzLoopFlat",
       "knob_xyz_loop_flat",
       {0, 1},
       1,
       {},
       "one flat 512-iteration loop instead of z/y/x"},
      {"xyz_unroll",
       "XyzUnroll",
       "knob_xyz_unroll",
       {1, 2, 4, 8},
       1,
       {},
       "unroll factor of the voxel loop"},
      {"entryid_unroll",
       "EntryIdUnroll",
       "knob_entryid_unroll",
       {1, 2, 4},
       1,
       {},
       "unroll factor of the block loop"},
      {"voxel_unroll",
       "VoxelUnroll",
       "knob_voxel_unroll",
       {1, 2, 4, 8},
       1,
       {},
       "unroll factor of the block copy-in loop"},
      {"voxel_out_unroll",
       "VoxelOutUnroll",
       "knob_voxel_out_unroll",
       {1, 2, 4, 8},
       1,
       {},
       "unroll factor of the block copy-out loop"},
      {"depth_local",
       "DepthLocal",
       "knob_depth_local",
       {0, 1},
       0,
       {},
       "the whole depth image in local memory"},
      {"branch_pos",
       "BranchPos",
       "knob_branch_pos",
       {0, 1},
       1,
       {},
       "read the voxel before the projection (0) or after the depth tests (1)"},
      {"voxel_vector",
       "",
       "",
       {1, 8, 16},
       1,
       {},
       "ours: voxels per work-item step as an OpenCL vector (8: an x-row, 16: two), every lane "
       "updated branch-free; 1 the scalar forms"},
  };
  auto v = [](const KnobSet& k, const char* n) { return k.get(n); };
  s.rules = {
      {"F1", "xyz_loop and entryid_loop cannot both be work-items",
       [=](const KnobSet& k) {
         return !(v(k, "xyz_loop") == kWorkItems && v(k, "entryid_loop") == kWorkItems);
       }},
      {"F2", "compute_units > 1 only with entryid_loop = wg",
       [=](const KnobSet& k) {
         return v(k, "compute_units") == 1 || v(k, "entryid_loop") == kWorkGroup;
       }},
      {"F3", "entryid_num_wi is 64 unless entryid_loop = wi",
       [=](const KnobSet& k) {
         return v(k, "entryid_num_wi") == 64 || v(k, "entryid_loop") == kWorkItems;
       }},
      {"F4", "xyz_loop = wi has no voxel loop: xyz_loop_flat = 1 and xyz_unroll = 1",
       [=](const KnobSet& k) {
         return v(k, "xyz_loop") == kLoop ||
                (v(k, "xyz_loop_flat") == 1 && v(k, "xyz_unroll") == 1);
       }},
      {"F5", "cache_voxels = 0 has no copy loops: voxel_unroll = voxel_out_unroll = 1",
       [=](const KnobSet& k) {
         return v(k, "cache_voxels") != 0 ||
                (v(k, "voxel_unroll") == 1 && v(k, "voxel_out_unroll") == 1);
       }},
      {"F6", "entryid_unroll > 1 only with entryid_loop = loop",
       [=](const KnobSet& k) {
         return v(k, "entryid_unroll") == 1 || v(k, "entryid_loop") == kLoop;
       }},
      {"F7", "depth_local = 1 needs hardcode_size = 1",
       [=](const KnobSet& k) { return v(k, "depth_local") == 0 || v(k, "hardcode_size") == 1; }},
      {"F8", "simd > 1 needs work-items for the voxels (xyz_loop = wi)",
       [=](const KnobSet& k) { return v(k, "simd") == 1 || v(k, "xyz_loop") == kWorkItems; }},
      {"F9",
       "voxel_vector > 1 needs a voxel loop without a block cache (xyz_loop = loop, "
       "xyz_loop_flat = 1, cache_voxels = 0) and has no branch to place (branch_pos = 1)",
       [=](const KnobSet& k) {
         return v(k, "voxel_vector") == 1 ||
                (v(k, "xyz_loop") == kLoop && v(k, "xyz_loop_flat") == 1 &&
                 v(k, "cache_voxels") == 0 && v(k, "branch_pos") == 1);
       }},
  };
  return s;
}

KnobSpace make_raycast() {
  KnobSpace s{KernelKind::kRaycast, {}, {}};
  s.knobs = {
      {"interpolate",
       "Interpolate",
       "knob_interpolate",
       {0, 1},
       1,
       {},
       "trilinear sdf near the surface"},
      {"refine",
       "Refine",
       "knob_refine",
       {0, 1},
       1,
       {},
       "one more interpolated correction after the crossing"},
      {"index_cache",
       "IndexCache",
       "knob_index_cache",
       {0, 1},
       1,
       {},
       "remember the last block looked up"},
      {"hash_clcache",
       "HashClcache",
       "knob_hash_clcache",
       {0, 1},
       0,
       {},
       "compiler cache for hash loads (FPGA)",
       true},
      {"voxel_clcache",
       "VoxelClcache",
       "knob_voxel_clcache",
       {0, 1},
       0,
       {},
       "compiler cache for voxel loads (FPGA)",
       true},
      {"hardcode_size",
       "HardcodeSize",
       "knob_hardcode_size",
       {0, 1},
       0,
       {},
       "image size as a compile-time constant"},
      {"use_wi",
       "UseWI",
       "knob_use_wi",
       {0, 1},
       1,
       {},
       "one work-item looping over pixels (0) or one per pixel (1)"},
      {"minmax",
       "Minmax",
       "knob_minmax",
       {0, 1, 2},
       2,
       {"none", "end", "both"},
       "0 march to max depth; 1 end from the range image; 2 start and end from it"},
      {"ray_vector",
       "",
       "",
       {1, 8, 16},
       1,
       {},
       "ours: rays of a row per work-item, marched in lock step as OpenCL vectors; 1 a ray "
       "each"},
  };
  auto v = [](const KnobSet& k, const char* n) { return k.get(n); };
  s.rules = {
      {"R1", "ray_vector > 1 needs work-items for the pixels (use_wi = 1)",
       [=](const KnobSet& k) { return v(k, "ray_vector") == 1 || v(k, "use_wi") == 1; }},
  };
  return s;
}

KnobSpace make_combined() {
  KnobSpace s{KernelKind::kCombined, {}, {}};
  s.knobs = {
      {"sdf_local", "SdfLocal", "knob_sdf_local", {0, 1}, 0, {}, "projection map in local memory"},
      {"hardcode_size",
       "HardcodeSize",
       "knob_hardcode_size",
       {0, 1},
       0,
       {},
       "image size as a compile-time constant"},
      {"depth_local",
       "DepthLocal",
       "knob_depth_local",
       {0, 1},
       0,
       {},
       "the whole depth image in local memory"},
      {"entryid_loop",
       "EntryIdLoop",
       "knob_entryid_loop",
       {0, 1, 2},
       2,
       {"loop", "wi", "wg"},
       "the visible blocks (the paper: loop only; wi and wg are ours and need sdf_race = 0 or "
       "accept races)"},
      {"entryid_num_wi",
       "",
       "",
       {16, 32, 64, 128, 256},
       64,
       {},
       "work-group size when blocks are work-items"},
      {"xyz_loop",
       "XyzLoop",
       "knob_xyz_loop",
       {0, 1},
       1,
       {"loop", "wi"},
       "the 512 voxels: a loop, or work-items"},
      {"voxel_cache",
       "VoxelCache",
       "knob_voxel_cache",
       {0, 1, 2},
       0,
       {},
       "as cache_voxels of Depth Fusion"},
      {"entryid_unroll",
       "EntryIdUnroll",
       "knob_entryid_unroll",
       {1, 2, 4},
       1,
       {},
       "unroll factor of the block loop"},
      {"xyz_flat",
       "XyzFlat",
       "knob_xyz_flat",
       {0, 1},
       0,
       {},
       "one flat voxel loop instead of z/y/x"},
      {"xyz_unroll",
       "XyzUnroll",
       "knob_xyz_unroll",
       {1, 2, 4, 8},
       1,
       {},
       "unroll factor of the voxel loop"},
      {"voxel_unroll",
       "VoxelUnroll",
       "knob_voxel_unroll",
       {1, 2, 4, 8},
       1,
       {},
       "unroll factor of the copy-in loop"},
      {"voxel_out_unroll",
       "VoxelOutUnroll",
       "knob_voxel_out_unroll",
       {1, 2, 4, 8},
       1,
       {},
       "unroll of the copy-out loop"},
      {"sdf_race",
       "",
       "",
       {0, 1},
       0,
       {"atomic", "race"},
       "projection-map update: 0 race-free (64-bit atomic min), 1 unsynchronised as in the paper"},
      {"voxel_vector", "", "", {1, 8, 16}, 1, {}, "ours: as voxel_vector of Depth Fusion"},
  };
  auto v = [](const KnobSet& k, const char* n) { return k.get(n); };
  s.rules = {
      {"C1", "xyz_loop and entryid_loop cannot both be work-items",
       [=](const KnobSet& k) {
         return !(v(k, "xyz_loop") == kWorkItems && v(k, "entryid_loop") == kWorkItems);
       }},
      {"C2", "entryid_num_wi is 64 unless entryid_loop = wi",
       [=](const KnobSet& k) {
         return v(k, "entryid_num_wi") == 64 || v(k, "entryid_loop") == kWorkItems;
       }},
      {"C3", "xyz_loop = wi has no voxel loop: xyz_flat = 0 and xyz_unroll = 1",
       [=](const KnobSet& k) {
         return v(k, "xyz_loop") == kLoop || (v(k, "xyz_flat") == 0 && v(k, "xyz_unroll") == 1);
       }},
      {"C4", "voxel_cache = 0 has no copy loops: voxel_unroll = voxel_out_unroll = 1",
       [=](const KnobSet& k) {
         return v(k, "voxel_cache") != 0 ||
                (v(k, "voxel_unroll") == 1 && v(k, "voxel_out_unroll") == 1);
       }},
      {"C5", "entryid_unroll > 1 only with entryid_loop = loop",
       [=](const KnobSet& k) {
         return v(k, "entryid_unroll") == 1 || v(k, "entryid_loop") == kLoop;
       }},
      {"C6", "depth_local = 1 needs hardcode_size = 1",
       [=](const KnobSet& k) { return v(k, "depth_local") == 0 || v(k, "hardcode_size") == 1; }},
      {"C7", "sdf_local = 1 needs a single work-group (entryid_loop = loop)",
       [=](const KnobSet& k) { return v(k, "sdf_local") == 0 || v(k, "entryid_loop") == kLoop; }},
      {"C8",
       "sdf_race = 1 only where voxels run in parallel (not entryid_loop = loop with xyz_loop = "
       "loop)",
       [=](const KnobSet& k) {
         return v(k, "sdf_race") == 0 ||
                !(v(k, "entryid_loop") == kLoop && v(k, "xyz_loop") == kLoop);
       }},
      {"C9",
       "voxel_vector > 1 needs a voxel loop without a block cache (xyz_loop = loop, xyz_flat = 1, "
       "voxel_cache = 0)",
       [=](const KnobSet& k) {
         return v(k, "voxel_vector") == 1 ||
                (v(k, "xyz_loop") == kLoop && v(k, "xyz_flat") == 1 && v(k, "voxel_cache") == 0);
       }},
  };
  return s;
}

KnobSpace make_icp() {
  KnobSpace s{KernelKind::kIcp, {}, {}};
  s.knobs = {
      {"point_interpolation",
       "PointInterpolation",
       "knob_point_interpolation",
       {0, 1},
       1,
       {},
       "bilinear lookup of the model points"},
      {"normal_interpolation",
       "NormalInterpolation",
       "knob_normal_interpolation",
       {0, 1},
       1,
       {},
       "bilinear lookup of the model normals (a no-op in the paper's release; works here)"},
      {"nabla_unroll",
       "NablaUnroll",
       "knob_nabla_unroll",
       {0, 1},
       1,
       {},
       "unroll the gradient terms"},
      {"hessian_unroll",
       "HessianUnroll",
       "knob_hessian_unroll",
       {0, 1},
       1,
       {},
       "unroll the Hessian terms"},
      {"branch",
       "Branch",
       "knob_branch",
       {0, 1},
       1,
       {},
       "1 skip the translation terms in rotation-only iterations; 0 always compute all 6 DoF"},
      {"nabla_sumtype",
       "NablaSumtype",
       "knob_nabla_sumtype",
       {0, 1, 2},
       1,
       {"loop", "unrolled", "shift"},
       "how the gradient sums accumulate"},
      {"hessian_sumtype",
       "HessianSumtype",
       "knob_hessian_sumtype",
       {0, 1, 2},
       1,
       {"loop", "unrolled", "shift"},
       "how the Hessian sums accumulate"},
      {"shift_register",
       "ShiftRegister",
       "knob_shift_register",
       {2, 4, 8, 16},
       2,
       {},
       "shift-register depth"},
      {"flatten_loop",
       "FlattenLoop",
       "knob_flatten_loop",
       {0, 1},
       1,
       {},
       "one pixel loop instead of y/x"},
      {"use_wi",
       "UseWI",
       "knob_use_wi",
       {0, 1},
       1,
       {},
       "0 one work-item over all pixels; 1 work-groups reducing in local memory (the paper's was "
       "disabled)"},
      {"wg_size", "", "", {32, 64, 128, 256}, 128, {}, "work-group size with use_wi = 1"},
      {"pixel_vector",
       "",
       "",
       {1, 8, 16},
       1,
       {},
       "ours: pixels per work-item step as an OpenCL vector, one vector sum per term; 1 the "
       "scalar loop"},
  };
  auto v = [](const KnobSet& k, const char* n) { return k.get(n); };
  s.rules = {
      {"I1", "shift_register is 2 unless a sum type is the shift register",
       [=](const KnobSet& k) {
         return v(k, "shift_register") == 2 || v(k, "nabla_sumtype") == 2 ||
                v(k, "hessian_sumtype") == 2;
       }},
      {"I2", "wg_size is 128 unless use_wi = 1",
       [=](const KnobSet& k) { return v(k, "wg_size") == 128 || v(k, "use_wi") == 1; }},
      {"I3",
       "pixel_vector > 1 needs the flat pixel loop (flatten_loop = 1) and sums without a shift "
       "register (nabla_sumtype, hessian_sumtype not shift)",
       [=](const KnobSet& k) {
         return v(k, "pixel_vector") == 1 ||
                (v(k, "flatten_loop") == 1 && v(k, "nabla_sumtype") != 2 &&
                 v(k, "hessian_sumtype") != 2);
       }},
  };
  return s;
}

}  // namespace

const char* kernel_kind_name(KernelKind kind) {
  switch (kind) {
    case KernelKind::kFusion:
      return "fusion";
    case KernelKind::kRaycast:
      return "raycast";
    case KernelKind::kCombined:
      return "combined";
    case KernelKind::kIcp:
      return "icp";
  }
  return "?";
}

KernelKind parse_kernel_kind(const std::string& name) {
  for (KernelKind k : all_kernel_kinds())
    if (name == kernel_kind_name(k)) return k;
  if (name == "depth_fusion") return KernelKind::kFusion;
  if (name == "raycasting") return KernelKind::kRaycast;
  throw Error(fmt::format("unknown kernel '{}' (fusion, raycast, combined, icp)", name));
}

std::vector<KernelKind> all_kernel_kinds() {
  return {KernelKind::kFusion, KernelKind::kRaycast, KernelKind::kCombined, KernelKind::kIcp};
}

const KnobDef* KnobSpace::find(const std::string& name) const {
  for (const KnobDef& k : knobs)
    if (k.name == name || (!k.paper_name.empty() && k.paper_name == name) ||
        (!k.csv_column.empty() && k.csv_column == name))
      return &k;
  return nullptr;
}

std::size_t KnobSpace::product_size() const {
  std::size_t n = 1;
  for (const KnobDef& k : knobs) n *= k.values.size();
  return n;
}

const KnobSpace& knob_space(KernelKind kind) {
  static const KnobSpace fusion = make_fusion(), raycast = make_raycast(),
                         combined = make_combined(), icp = make_icp();
  switch (kind) {
    case KernelKind::kFusion:
      return fusion;
    case KernelKind::kRaycast:
      return raycast;
    case KernelKind::kCombined:
      return combined;
    case KernelKind::kIcp:
      return icp;
  }
  return fusion;
}

}  // namespace kf
