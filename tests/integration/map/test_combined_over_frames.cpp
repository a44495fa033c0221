// The Combined kernel over a sequence fused with ground-truth poses: its point map must keep
// its coverage and stay on the surface frame after frame (its points feed the tracker).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/pipeline/preprocess.hpp"
#include "knobfusion/synth/synthetic_sequence.hpp"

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

}  // namespace
}  // namespace kf
