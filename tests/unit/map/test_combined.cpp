// The Combined kernel (CPU) against fuse + ray cast without interpolation and refinement
// (RaycastO3), the comparison the paper makes: how many pixels get a surface point, and how
// far its points lie from the ray-cast ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "analytic_depth.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"

namespace kf {
namespace {

MapConfig config(int splat_radius_px) {
  MapConfig c;
  c.combined_splat_radius_px = splat_radius_px;
  c.num_buckets = 0x10000;
  c.excess_size = 0x2000;
  c.num_blocks = 0x3000;
  return c;
}

struct Comparison {
  double coverage = 0;  // pixels with a Combined point / pixels with a RaycastO3 point
  double both = 0;      // pixels with both / pixels with a RaycastO3 point
  double median_m = 0;  // median distance between the two points of a pixel
};

Comparison compare_with_raycast_o3(int splat_radius_px) {
  test::SphereAndWall scene;
  scene.second_sphere = std::make_pair(Eigen::Vector3d(0.35, -0.2, 1.8), 0.15);
  const PinholeIntrinsics K{320, 240, 262.5f, 262.5f, 159.5f, 119.5f};
  CpuMapBackend combined(config(splat_radius_px)), separate(config(splat_radius_px));
  RaycastResult c, o3;
  RaycastSettings o3_settings;
  o3_settings.interpolate = false;
  o3_settings.refine = false;
  for (int i = 0; i < 5; ++i) {
    Vector6d xi;
    xi << 0.01 * (i - 2), 0.005 * i, 0.0, 0.004 * i, -0.003 * i, 0.0;
    const Pose T = se3_exp(xi);
    const DepthImage depth = scene.render(K, T);
    const MapFrame frame{&depth, nullptr, K, T};
    combined.allocate(frame);
    combined.integrate_and_cast(frame, c);
    separate.allocate(frame);
    separate.integrate(frame);
    separate.raycast(K, T, o3_settings, o3);
  }
  long both = 0, o3_hits = 0, c_hits = 0;
  std::vector<double> distances;
  for (std::size_t i = 0; i < o3.points_W.size(); ++i) {
    const Float4 &a = c.points_W[i], &b = o3.points_W[i];
    c_hits += a.w > 0;
    o3_hits += b.w > 0;
    if (a.w > 0 && b.w > 0) {
      ++both;
      distances.push_back((Eigen::Vector3d(a.x, a.y, a.z) - Eigen::Vector3d(b.x, b.y, b.z)).norm());
    }
  }
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  Comparison out;
  out.median_m = distances[distances.size() / 2];
  out.coverage = static_cast<double>(c_hits) / static_cast<double>(o3_hits);
  out.both = static_cast<double>(both) / static_cast<double>(o3_hits);
  return out;
}

TEST(Combined, PaperFillCoversMostPixelsCloseToRaycastO3) {
  const Comparison c = compare_with_raycast_o3(0);
  RecordProperty("coverage_vs_o3", std::to_string(c.coverage));
  RecordProperty("median_distance_m", std::to_string(c.median_m));
  // Measured: at 1.2-2.5 m a voxel covers 1-2 pixels, so with the 3x3 fill nearly every pixel
  // the ray cast finds gets a point; the points agree to a fraction of a voxel.
  EXPECT_GT(c.coverage, 0.85);
  EXPECT_LE(c.coverage, 1.05);
  EXPECT_LT(c.median_m, 0.008);  // measured 5.4 mm: about half a voxel
  EXPECT_GT(c.both, 0.8);
}

TEST(Combined, FootprintSplatCoversThePixelsOfRaycastO3CloserStill) {
  const Comparison paper = compare_with_raycast_o3(0), splat = compare_with_raycast_o3(3);
  RecordProperty("coverage_vs_o3", std::to_string(splat.coverage));
  RecordProperty("median_distance_m", std::to_string(splat.median_m));
  std::printf("splat: coverage %.4f both %.4f median %.5f m; paper fill: %.4f %.4f %.5f m\n",
              splat.coverage, splat.both, splat.median_m, paper.coverage, paper.both,
              paper.median_m);
  EXPECT_GT(splat.both, 0.97);                // every pixel the ray cast finds, nearly
  EXPECT_LE(splat.coverage, 1.05);            // and not many more (splats end at silhouettes)
  EXPECT_LT(splat.median_m, paper.median_m);  // on its own ray: closer to the cast point
}

}  // namespace
}  // namespace kf
