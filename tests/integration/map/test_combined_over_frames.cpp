// The Combined kernel over a sequence fused with ground-truth poses: its point map must keep
// its coverage and stay on the surface frame after frame (its points feed the tracker).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/pipeline/preprocess.hpp"
#include "knobfusion/synth/synthetic_sequence.hpp"
#include "test_util.hpp"

namespace kf {
namespace {

struct PointMapStats {
  double coverage = 0;      // pixels with a point / pixels with depth
  double normal_cover = 0;  // pixels with a normal / pixels with depth
  double rms_sdf_m = 0;     // RMS exact distance of the points to the surface
};

PointMapStats measure(const RaycastResult& cast, const DepthImage& depth,
                      const synth::SyntheticSequence& sequence) {
  long with_depth = 0, with_point = 0, with_normal = 0;
  double sum_sq = 0;
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x) {
      if (!(depth.at(x, y) > 0)) continue;
      ++with_depth;
      const Float4& p = cast.points_W.at(x, y);
      if (p.w <= 0) continue;
      ++with_point;
      with_normal += cast.normals_W.at(x, y).w > 0;
      const double d = sequence.scene().sdf(Eigen::Vector3d(p.x, p.y, p.z));
      sum_sq += d * d;
    }
  PointMapStats s;
  s.coverage = static_cast<double>(with_point) / with_depth;
  s.normal_cover = static_cast<double>(with_normal) / with_depth;
  s.rms_sdf_m = std::sqrt(sum_sq / std::max(1L, with_point));
  return s;
}

TEST(CombinedOverFrames, PointMapKeepsItsCoverageAndStaysOnTheSurface) {
  synth::SyntheticSequence sequence(synth::parse_synthetic_spec("synthetic:frames=40,noise=none"));
  CpuMapBackend map{MapConfig{}};
  RaycastResult cast;
  std::vector<PointMapStats> stats;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    DepthImage depth;
    preprocess_depth(sequence.load(i).depth_m, PreprocessConfig{}, depth);
    const MapFrame frame{&depth, nullptr, sequence.intrinsics(), *sequence.ground_truth_pose(i)};
    map.allocate(frame);
    map.integrate_and_cast(frame, cast);
    stats.push_back(measure(cast, depth, sequence));
    std::printf("frame %zu coverage %.3f normals %.3f rms %.4f m\n", i, stats.back().coverage,
                stats.back().normal_cover, stats.back().rms_sdf_m);
  }
  for (std::size_t i = 1; i < stats.size(); ++i) {
    EXPECT_GT(stats[i].coverage, 0.8 * stats[1].coverage) << "frame " << i;
    EXPECT_LT(stats[i].rms_sdf_m, 0.01) << "frame " << i;
  }
}

// The fraction of valid-depth pixels with a model point and with a normal, per frame, over the
// first `frames` frames of fr1/xyz fused with their ground-truth poses.
std::vector<std::pair<double, double>> fr1_coverage(int splat_radius_px, std::size_t frames) {
  const auto sequence = open_dataset_folder(test::tum_fr1_xyz_dir(), DatasetOptions{});
  MapConfig config;
  config.combined_splat_radius_px = splat_radius_px;
  CpuMapBackend map{config};
  RaycastResult cast;
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < frames; ++i) {
    const std::optional<Pose> T = sequence->ground_truth_pose(i);
    if (!T) continue;
    DepthImage depth;
    preprocess_depth(sequence->load(i).depth_m, PreprocessConfig{}, depth);
    const MapFrame frame{&depth, nullptr, sequence->intrinsics(), *T};
    map.allocate(frame);
    map.integrate_and_cast(frame, cast);
    long valid = 0, points = 0, normals = 0;
    for (int y = 0; y < depth.height(); ++y)
      for (int x = 0; x < depth.width(); ++x) {
        if (!(depth.at(x, y) > 0)) continue;
        ++valid;
        points += cast.points_W.at(x, y).w > 0;
        normals += cast.normals_W.at(x, y).w > 0;
      }
    out.emplace_back(static_cast<double>(points) / valid, static_cast<double>(normals) / valid);
  }
  return out;
}

// Close range (fr1/xyz comes to about 0.5 m of the desk near frame 36), where a voxel spans
// several pixels: the paper's one-pixel fill leaves most pixels without a normal; the footprint
// splat keeps the model map dense enough to track against.
TEST(CombinedOverFrames, Fr1CloseRangeFootprintSplatKeepsTheModelDense) {
  if (!std::filesystem::exists(test::tum_fr1_xyz_dir() + "/depth.txt"))
    GTEST_SKIP() << "TUM fr1/xyz not found at " << test::tum_fr1_xyz_dir();
  const auto paper = fr1_coverage(0, 40), splat = fr1_coverage(3, 40);
  ASSERT_EQ(paper.size(), splat.size());
  double paper_min_points = 1, paper_min_normals = 1, splat_min_points = 1, splat_min_normals = 1;
  for (std::size_t i = 0; i < splat.size(); ++i) {
    paper_min_points = std::min(paper_min_points, paper[i].first);
    paper_min_normals = std::min(paper_min_normals, paper[i].second);
    splat_min_points = std::min(splat_min_points, splat[i].first);
    splat_min_normals = std::min(splat_min_normals, splat[i].second);
  }
  // The figures docs/knobs.md quotes.
  std::printf(
      "paper fill: frame 0 points %.3f normals %.3f; min over 40 frames points %.3f "
      "normals %.3f\nsplat: min over 40 frames points %.3f normals %.3f\n",
      paper[0].first, paper[0].second, paper_min_points, paper_min_normals, splat_min_points,
      splat_min_normals);
  EXPECT_LT(paper_min_normals, 0.3);  // measured 0.16: why --combined-splat 0 loses tracking
  EXPECT_GT(splat_min_points, 0.9);
  EXPECT_GT(splat_min_normals, 0.8);
}

}  // namespace
}  // namespace kf
