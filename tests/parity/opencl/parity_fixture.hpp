#pragma once
// Shared set-up of the OpenCL parity tests: one device for the whole run, two scenes (an
// analytic one and the first frames of fr1/xyz with ground-truth poses), and comparisons of
// device results with the CPU backend's.
#include <gtest/gtest.h>

#include <initializer_list>
#include <memory>
#include <vector>

#include "analytic_depth.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/backend/opencl/opencl_map_backend.hpp"

namespace kf::test {

// The OpenCL device of the tests ($KF_OPENCL_DEVICE selects one), or null when none exists:
// then the tests are skipped with a message, never passed silently.
std::shared_ptr<ClDevice> parity_device();

#define KF_REQUIRE_OPENCL()                                               \
  do {                                                                    \
    if (!::kf::test::parity_device()) GTEST_SKIP() << "no OpenCL device"; \
  } while (0)

struct ParityFrame {
  DepthImage depth;
  Pose T_W_C;
};

struct ParityScene {
  std::string name;
  PinholeIntrinsics K;
  std::vector<ParityFrame> frames;  // fused
  ParityFrame view;                 // cast from (its depth builds the visible list)
};

MapConfig parity_map_config();
const ParityScene& synthetic_scene();  // sphere-and-wall scene at 320x240
const ParityScene* tum_scene();        // fr1/xyz frames, or null without the data
// The scenes to test on: the synthetic one, and fr1/xyz when present.
std::vector<const ParityScene*> parity_scenes();

// Feeds the scene's frames through backend (allocate + integrate each), with `color` as every
// frame's colour image when given.
void fuse_scene(MapBackend& backend, const ParityScene& scene, const ColorImage* color = nullptr);

// A fixed colour pattern of the scene's image size (for colour fusion).
ColorImage parity_color(const PinholeIntrinsics& K);

// Largest |difference| of sdf (fixed-point units) and weight over the allocated blocks, and
// whether both maps allocated the same blocks.
struct VoxelDiff {
  int max_sdf = 0;
  int max_weight = 0;
  long voxels_differing = 0;
  bool same_blocks = true;
};
VoxelDiff compare_voxels(const TsdfMap& a, const TsdfMap& b);

// The scene fused by the CPU backend and by the device under Depth Fusion knob set `fusion`.
struct FusionComparison {
  VoxelDiff diff;
  int cpu_blocks = 0;           // allocated by the CPU backend
  long colours_differing = -1;  // voxels whose colour differs (-1: colour not fused)
  long coloured_voxels = 0;     // voxels with a colour weight, on the CPU backend
};
FusionComparison fuse_on_both(const KnobSet& fusion, const ParityScene& scene,
                              bool with_color = false);

// Knob sets written out by hand (our names, other knobs at their defaults), each validated.
std::vector<KnobSet> parsed_knob_sets(KernelKind kind, std::initializer_list<const char*> texts);

// What the parity device cannot run at the scenes' 320x240 (device_objection: local memory,
// work-group size, extensions), e.g. the 600-900 KB SdfLocal designs on a CPU device whose
// local memory is its 512 KB L2: those sets are left out of a sweep, not failed or skipped.
// Without a device every set is kept (the tests then skip).
bool parity_device_refuses(const KnobSet& set);
// The sets of `sets` the parity device can run.
std::vector<KnobSet> runnable_knob_sets(const std::vector<KnobSet>& sets);
// `count` valid sets the parity device can run, stratified: stratified_knob_sets(kind, count,
// seed) with the refused ones replaced from the samples of the following seeds.
std::vector<KnobSet> runnable_stratified_knob_sets(KernelKind kind, std::size_t count,
                                                   std::uint64_t seed);

// Ray casting's sweep: every valid set with ray_vector = 1 (the paper's space), then a
// stratified sample of kRaycastVectorSample valid sets with ray_vector > 1.
constexpr std::size_t kRaycastVectorSample = 64;
std::vector<KnobSet> raycast_parity_sets();

// Hit agreement and point distance between two point maps.
struct PointDiff {
  long hits_a = 0, hits_b = 0, hit_mismatch = 0;
  double max_distance_m = 0;
  long far_points = 0;  // both hit, further apart than `far_m`
};
PointDiff compare_points(const Image<Float4>& a, const Image<Float4>& b, double far_m);

}  // namespace kf::test
