// The model's colour at ray-cast points (kf_read_color_interpolated via the CPU backend): exact
// on a colour field that is linear in the voxel coordinates (trilinear interpolation reproduces
// it), across block borders, with uncoloured voxels left out and renormalised, and nothing
// where less than half of the trilinear weight has colour or where there is no point.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "knobfusion/backend/cpu/cpu_block_index.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/core/error.hpp"

namespace kf {
namespace {

constexpr float kVoxelM = 0.01f;

MapConfig small_color_map() {
  MapConfig c;
  c.num_buckets = 1 << 12;
  c.excess_size = 1 << 10;
  c.num_blocks = 64;
  c.with_color = true;
  return c;
}

// The colour field: linear in the voxel coordinates.
Float4 field(float vx, float vy, float vz) {
  return Float4{10.0f + 3.0f * vx, 20.0f + 2.0f * vy, 30.0f + 4.0f * vz, 1.0f};
}

// Blocks 0..2 x 0..1 x 0..1 (24 x 16 x 16 voxels), every voxel with vx < colored_below_x
// coloured by field(), the rest allocated without colour.
void fill(TsdfMap& map, int colored_below_x) {
  for (int bz = 0; bz < 2; ++bz)
    for (int by = 0; by < 2; ++by)
      for (int bx = 0; bx < 3; ++bx) {
        int slot = -1;
        ASSERT_EQ(map.find_or_insert({bx, by, bz}, &slot), InsertResult::kAllocated);
        const int ptr = map.find_block({bx, by, bz});
        for (int lz = 0; lz < KF_BLOCK_SIZE; ++lz)
          for (int ly = 0; ly < KF_BLOCK_SIZE; ++ly)
            for (int lx = 0; lx < KF_BLOCK_SIZE; ++lx) {
              const int vx = bx * KF_BLOCK_SIZE + lx, vy = by * KF_BLOCK_SIZE + ly,
                        vz = bz * KF_BLOCK_SIZE + lz;
              const Float4 c = field(vx, vy, vz);
              kf_voxel_rgb& rgb = map.colors()[ptr * KF_BLOCK_VOXELS + kf_voxel_linear(lx, ly, lz)];
              rgb = vx < colored_below_x
                        ? kf_voxel_rgb{static_cast<kf_uchar>(c.x), static_cast<kf_uchar>(c.y),
                                       static_cast<kf_uchar>(c.z), 1}
                        : kf_voxel_rgb{0, 0, 0, 0};
            }
      }
}

// A model of `points` given in voxel units (w = 1), or no point (w = 0).
RaycastResult model_of(const std::vector<Float4>& points_vox) {
  RaycastResult model;
  model.points_W.resize(static_cast<int>(points_vox.size()), 1);
  for (std::size_t i = 0; i < points_vox.size(); ++i) {
    const Float4 p = points_vox[i];
    model.points_W.data()[i] = Float4{p.x * kVoxelM, p.y * kVoxelM, p.z * kVoxelM, p.w};
  }
  return model;
}

RaycastResult sampled(const TsdfMap& map, const std::vector<Float4>& points_vox) {
  CpuBlockIndex index;
  index.rebuild(map);
  RaycastResult model = model_of(points_vox);
  cpu_sample_model_colors(map, index, model);
  return model;
}

TEST(ModelColors, TrilinearOverALinearFieldIsExactAcrossBlockBorders) {
  TsdfMap map(small_color_map());
  fill(map, 1 << 20);  // all coloured
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(0.0f, 22.99f), yz(0.0f, 14.99f);
  std::vector<Float4> points;
  for (int i = 0; i < 400; ++i) points.push_back({x(rng), yz(rng), yz(rng), 1.0f});
  // Straddling the borders between blocks in x, y and z at once.
  points.push_back({7.5f, 7.25f, 7.75f, 1.0f});
  points.push_back({15.9f, 7.01f, 7.99f, 1.0f});
  const RaycastResult model = sampled(map, points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Float4 want = field(points[i].x, points[i].y, points[i].z);
    const Float4 got = model.colors.data()[i];
    ASSERT_EQ(got.w, 1.0f) << "point " << i;
    EXPECT_NEAR(got.x, want.x, 1e-3) << "point " << i;
    EXPECT_NEAR(got.y, want.y, 1e-3) << "point " << i;
    EXPECT_NEAR(got.z, want.z, 1e-3) << "point " << i;
  }
}

TEST(ModelColors, UncolouredVoxelsAreLeftOutAndTooLittleColourIsNone) {
  TsdfMap map(small_color_map());
  fill(map, 12);  // vx >= 12 without colour
  const RaycastResult model = sampled(map, {
                                               {11.2f, 5.5f, 5.5f, 1.0f},  // 0.8 of the weight
                                               {11.7f, 5.5f, 5.5f, 1.0f},  // 0.3 of it
                                               {30.0f, 5.5f, 5.5f, 1.0f},  // no block there
                                               {5.0f, 5.5f, 5.5f, 0.0f},   // no point
                                           });
  const Float4* c = model.colors.data();
  // Only the x = 11 face has colour: the renormalised weights give its colour.
  ASSERT_EQ(c[0].w, 1.0f);
  EXPECT_NEAR(c[0].x, field(11.0f, 5.5f, 5.5f).x, 1e-3);
  EXPECT_NEAR(c[0].y, field(11.0f, 5.5f, 5.5f).y, 1e-3);
  EXPECT_EQ(c[1].w, 0.0f);
  EXPECT_EQ(c[2].w, 0.0f);
  EXPECT_EQ(c[3].w, 0.0f);
}

TEST(ModelColors, AMapWithoutColourIsRefusedNamingTheSetting) {
  MapConfig config = small_color_map();
  config.with_color = false;
  CpuMapBackend backend(config);
  RaycastResult model = model_of({{1.0f, 1.0f, 1.0f, 1.0f}});
  try {
    backend.sample_model_colors(model);
    ADD_FAILURE() << "a map without colour was sampled";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--color"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kf
