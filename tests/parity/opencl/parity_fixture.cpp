#include "parity_fixture.hpp"

#include <algorithm>
#include <cstdlib>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/pipeline/preprocess.hpp"
#include "test_util.hpp"

namespace kf::test {

std::shared_ptr<ClDevice> parity_device() {
  static std::shared_ptr<ClDevice> device = [] {
    try {
      const char* spec = std::getenv("KF_OPENCL_DEVICE");
      return ClDevice::open(spec != nullptr ? spec : "");
    } catch (const Error&) {
      return std::shared_ptr<ClDevice>();
    }
  }();
  return device;
}

MapConfig parity_map_config() {
  MapConfig c;
  c.num_buckets = 0x10000;
  c.excess_size = 0x2000;
  c.num_blocks = 0x3000;
  return c;
}

const ParityScene& synthetic_scene() {
  static const ParityScene scene = [] {
    SphereAndWall world;
    world.second_sphere = std::make_pair(Eigen::Vector3d(0.35, -0.2, 1.8), 0.15);
    ParityScene s;
    s.name = "synthetic";
    s.K = {320, 240, 262.5f, 262.5f, 159.5f, 119.5f};
    auto pose = [](int i) {
      Vector6d xi;
      xi << 0.015 * (i - 2), 0.01 * (i % 2), 0.005 * i, 0.01 * (i % 3), -0.008 * i, 0.004 * i;
      return se3_exp(xi);
    };
    for (int i = 0; i < 4; ++i) s.frames.push_back({world.render(s.K, pose(i)), pose(i)});
    s.view = {world.render(s.K, pose(5)), pose(5)};
    return s;
  }();
  return scene;
}

const ParityScene* tum_scene() {
  static const std::unique_ptr<ParityScene> scene = []() -> std::unique_ptr<ParityScene> {
    std::unique_ptr<Sequence> seq;
    try {
      seq = open_dataset_folder(tum_fr1_xyz_dir(), DatasetOptions{});
    } catch (const Error&) {
      return nullptr;
    }
    auto s = std::make_unique<ParityScene>();
    s->name = "fr1_xyz";
    s->K = seq->intrinsics();
    auto frame = [&](std::size_t i) {
      ParityFrame f;
      preprocess_depth(seq->load(i).depth_m, PreprocessConfig{}, f.depth);
      f.T_W_C = *seq->ground_truth_pose(i);
      return f;
    };
    for (std::size_t i : {0, 6, 12}) s->frames.push_back(frame(i));
    s->view = frame(15);
    return s;
  }();
  return scene.get();
}

std::vector<const ParityScene*> parity_scenes() {
  std::vector<const ParityScene*> out{&synthetic_scene()};
  if (const ParityScene* tum = tum_scene()) out.push_back(tum);
  return out;
}

void fuse_scene(MapBackend& backend, const ParityScene& scene, const ColorImage* color) {
  for (const ParityFrame& f : scene.frames) {
    const MapFrame frame{&f.depth, color, scene.K, f.T_W_C};
    backend.allocate(frame);
    backend.integrate(frame);
  }
}

ColorImage parity_color(const PinholeIntrinsics& K) {
  ColorImage image(K.width, K.height);
  for (int y = 0; y < K.height; ++y)
    for (int x = 0; x < K.width; ++x)
      image.at(x, y) = Rgb8{static_cast<std::uint8_t>(7 * x), static_cast<std::uint8_t>(5 * y),
                            static_cast<std::uint8_t>(x + y)};
  return image;
}

FusionComparison fuse_on_both(const KnobSet& fusion, const ParityScene& scene, bool with_color) {
  MapConfig config = parity_map_config();
  config.with_color = with_color;
  const ColorImage color = parity_color(scene.K);
  CpuMapBackend cpu(config);
  fuse_scene(cpu, scene, with_color ? &color : nullptr);
  OpenClMapKnobs knobs;
  knobs.fusion = fusion;
  OpenClMapBackend device(config, parity_device(), knobs, scene.K.width, scene.K.height);
  fuse_scene(device, scene, with_color ? &color : nullptr);
  device.sync_to_host();
  FusionComparison out{compare_voxels(cpu.map(), device.map()), cpu.map().allocated_blocks()};
  if (with_color && out.diff.same_blocks) {
    out.colours_differing = 0;
    const std::size_t n = static_cast<std::size_t>(cpu.map().allocated_blocks()) * KF_BLOCK_VOXELS;
    const kf_voxel_rgb* a = cpu.map().colors();
    const kf_voxel_rgb* b = device.map().colors();
    for (std::size_t i = 0; i < n; ++i) {
      out.coloured_voxels += a[i].w > 0;
      out.colours_differing +=
          a[i].r != b[i].r || a[i].g != b[i].g || a[i].b != b[i].b || a[i].w != b[i].w;
    }
  }
  return out;
}

std::vector<KnobSet> parsed_knob_sets(KernelKind kind, std::initializer_list<const char*> texts) {
  std::vector<KnobSet> sets;
  for (const char* text : texts) {
    sets.push_back(KnobSet::parse(kind, text));
    validate_knob_set(sets.back());
  }
  return sets;
}

bool parity_device_refuses(const KnobSet& set) {
  const std::shared_ptr<ClDevice> device = parity_device();
  const PinholeIntrinsics& K = synthetic_scene().K;  // both scenes are 320x240
  return device && device_objection(set, device->limits(), K.width, K.height).has_value();
}

std::vector<KnobSet> runnable_knob_sets(const std::vector<KnobSet>& sets) {
  std::vector<KnobSet> out;
  for (const KnobSet& set : sets)
    if (!parity_device_refuses(set)) out.push_back(set);
  return out;
}

std::vector<KnobSet> runnable_stratified_knob_sets(KernelKind kind, std::size_t count,
                                                   std::uint64_t seed) {
  std::vector<KnobSet> out = runnable_knob_sets(stratified_knob_sets(kind, count, seed));
  // A bounded number of further samples: a device that refuses most of the space gets fewer.
  for (std::uint64_t more = seed + 1; out.size() < count && more <= seed + 16; ++more)
    for (const KnobSet& set : runnable_knob_sets(stratified_knob_sets(kind, count, more)))
      if (out.size() < count && std::find(out.begin(), out.end(), set) == out.end())
        out.push_back(set);
  return out;
}

std::vector<KnobSet> raycast_parity_sets() {
  std::vector<KnobSet> paper, vector_forms;
  for (const KnobSet& set : enumerate_knob_sets(KernelKind::kRaycast, true))
    (set.get("ray_vector") == 1 ? paper : vector_forms).push_back(set);
  for (const KnobSet& set : stratified_sample(vector_forms, kRaycastVectorSample, 1))
    paper.push_back(set);
  return paper;
}

VoxelDiff compare_voxels(const TsdfMap& a, const TsdfMap& b) {
  VoxelDiff d;
  d.same_blocks = a.allocated_slots() == b.allocated_slots();
  for (int slot : a.allocated_slots()) {
    const kf_hash_entry& ea = a.entries()[slot];
    const int pb = b.find_block({ea.x, ea.y, ea.z});
    if (pb < 0) {
      d.same_blocks = false;
      continue;
    }
    const kf_voxel* va = a.block(ea.ptr);
    const kf_voxel* vb = b.block(pb);
    for (int i = 0; i < KF_BLOCK_VOXELS; ++i) {
      const int ds = std::abs(va[i].sdf - vb[i].sdf), dw = std::abs(va[i].w - vb[i].w);
      d.max_sdf = std::max(d.max_sdf, ds);
      d.max_weight = std::max(d.max_weight, dw);
      d.voxels_differing += (ds != 0 || dw != 0);
    }
  }
  return d;
}

PointDiff compare_points(const Image<Float4>& a, const Image<Float4>& b, double far_m) {
  PointDiff d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool ha = a[i].w > 0, hb = b[i].w > 0;
    d.hits_a += ha;
    d.hits_b += hb;
    if (ha != hb) {
      ++d.hit_mismatch;
      continue;
    }
    if (!ha) continue;
    const double dist =
        (Eigen::Vector3d(a[i].x, a[i].y, a[i].z) - Eigen::Vector3d(b[i].x, b[i].y, b[i].z)).norm();
    d.max_distance_m = std::max(d.max_distance_m, dist);
    d.far_points += dist > far_m;
  }
  return d;
}

}  // namespace kf::test
