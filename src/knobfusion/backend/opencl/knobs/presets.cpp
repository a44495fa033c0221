#include "knobfusion/backend/opencl/knobs/presets.hpp"

#include <fmt/format.h>

#include "knobfusion/core/error.hpp"

namespace kf {

namespace {

KnobPreset make(const char* name, const char* description, const char* fusion, const char* raycast,
                const char* combined, const char* icp) {
  KnobPreset p;
  p.name = name;
  p.description = description;
  p.fusion = KnobSet::parse(KernelKind::kFusion, fusion);
  p.raycast = KnobSet::parse(KernelKind::kRaycast, raycast);
  p.combined = KnobSet::parse(KernelKind::kCombined, combined);
  p.icp = KnobSet::parse(KernelKind::kIcp, icp);
  p.texts = {{KernelKind::kFusion, fusion},
             {KernelKind::kRaycast, raycast},
             {KernelKind::kCombined, combined},
             {KernelKind::kIcp, icp}};
  for (KernelKind k : all_kernel_kinds()) validate_knob_set(p.get(k));
  return p;
}

std::vector<KnobPreset> make_presets() {
  return {
      make("default", "every knob at its default", "", "", "", ""),
      // The fastest designs measured on PoCL (docs/dse/, docs/benchmarks.md) that keep the
      // pipeline's accuracy knobs: interpolated and refined ray casting, interpolated ICP
      // lookups, a race-free Combined kernel; the vector loops (voxel_vector, pixel_vector) of
      // Depth Fusion, Combined and ICP (2-core Xeon, 100 frames of fr1/xyz, dse/remeasure_main.sh).
      make("cpu-fast", "fastest designs measured on a CPU OpenCL device (PoCL, docs/dse/)",
           "xyz_loop=loop,entryid_loop=wi,entryid_num_wi=64,hardcode_size=1,cache_voxels=0,"
           "xyz_loop_flat=1,xyz_unroll=1,depth_local=0,branch_pos=1,voxel_vector=16",
           "interpolate=1,refine=1,index_cache=1,hardcode_size=0,use_wi=1,minmax=both,ray_vector=8",
           "sdf_local=0,hardcode_size=1,depth_local=0,entryid_loop=wi,entryid_num_wi=64,xyz_loop="
           "loop,voxel_cache=0,xyz_flat=1,xyz_unroll=1,sdf_race=atomic,voxel_vector=16",
           "point_interpolation=1,normal_interpolation=1,nabla_unroll=1,hessian_unroll=1,branch=1,"
           "nabla_sumtype=unrolled,hessian_sumtype=unrolled,shift_register=2,flatten_loop=1,use_"
           "wi=1,wg_size=32,pixel_vector=16"),
      // Wide work-groups, the block in local memory: the usual shape for GPUs.
      make("gpu", "a GPU-shaped design: a work-group per block, voxels as work-items, local caches",
           "entryid_loop=wg,xyz_loop=wi,cache_voxels=1,branch_pos=1",
           "use_wi=1,interpolate=1,refine=1,index_cache=1,minmax=2",
           "entryid_loop=wg,xyz_loop=wi,voxel_cache=1,sdf_race=atomic",
           "use_wi=1,wg_size=256,flatten_loop=1,hessian_sumtype=unrolled,nabla_sumtype=unrolled,"
           "branch=1"),
      // The fastest fitting DE1-SoC designs of the paper's published results
      // (seed_dse/de1/16.1/fr1_room_100: minimum Fusion, Raycast, Tracking1 time with fit = Y).
      make("paper-de1-best",
           "the paper's fastest fitting designs on the DE1-SoC (its CSVs, fr1/room)",
           "simd=1,compute_units=1,xyz_loop=wi,entryid_loop=wg,entryid_num_wi=64,hardcode_size=0,"
           "cache_voxels=2,"
           "xyz_loop_flat=1,xyz_unroll=1,entryid_unroll=1,voxel_unroll=1,voxel_out_unroll=1,depth_"
           "local=0,branch_pos=1",
           "interpolate=0,refine=0,index_cache=1,hash_clcache=1,voxel_clcache=1,hardcode_size=1,"
           "use_wi=1,minmax=2",
           "sdf_local=0,hardcode_size=1,depth_local=0,entryid_loop=loop,xyz_loop=wi,voxel_cache=0,"
           "entryid_unroll=1,"
           "xyz_flat=0,xyz_unroll=1,voxel_unroll=1,voxel_out_unroll=1,sdf_race=race",
           "point_interpolation=0,normal_interpolation=1,nabla_unroll=1,hessian_unroll=1,branch=1,"
           "nabla_sumtype=unrolled,"
           "hessian_sumtype=loop,shift_register=2,flatten_loop=1,use_wi=0"),
      // What a small FPGA can hold per the paper's analysis: single work-items for ICP, the
      // uninterpolated ray cast; on CPUs and GPUs this runs, slowly, for comparison.
      make("fpga-de1-like",
           "small-FPGA-shaped designs (single work-item ICP, RaycastO3), as the paper's DE1 ones",
           "xyz_loop=wi,entryid_loop=wg,cache_voxels=2,xyz_loop_flat=1,branch_pos=1",
           "interpolate=0,refine=0,index_cache=1,hardcode_size=1,use_wi=1,minmax=2",
           "entryid_loop=loop,xyz_loop=wi,hardcode_size=1,sdf_race=race",
           "point_interpolation=0,normal_interpolation=1,branch=1,use_wi=0,flatten_loop=1"),
  };
}

}  // namespace

const KnobSet& KnobPreset::get(KernelKind kind) const {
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

const std::string& KnobPreset::text(KernelKind kind) const {
  return texts.at(kind);
}

const std::vector<KnobPreset>& knob_presets() {
  static const std::vector<KnobPreset> presets = make_presets();
  return presets;
}

const KnobPreset& knob_preset(const std::string& name) {
  for (const KnobPreset& p : knob_presets())
    if (p.name == name) return p;
  std::string names;
  for (const KnobPreset& p : knob_presets()) names += (names.empty() ? "" : ", ") + p.name;
  throw Error(fmt::format("unknown knob preset '{}' (presets: {})", name, names));
}

}  // namespace kf
