// The CPU ICP reduction on every SIMD target this machine runs: its point terms against
// shared/icp.h's kf_icp_point_term (bit for bit, every pixel, every knob), its normal equations
// against a one-term-at-a-time sum in double (to double rounding), and the same bits of the
// normal equations on every target and the scalar reference (so the same trajectories).
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cstring>

#include "fr1_frames.hpp"
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_icp_sums.hpp"
#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"
#include "knobfusion/backend/cpu/cpu_map_backend.hpp"
#include "knobfusion/tracking/depth_pyramid.hpp"
#include "reference_loops.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

// Frame 1 of the fixture against the model cast from frame 0's pose, with a perturbed pose.
struct IcpCase {
  CpuMapBackend map{MapConfig{}};
  RaycastResult model;
  DepthPyramid pyramid;
  Pose T_W_C;

  IcpCase() {
    const test::Fr1Frames& f = test::fr1_frames();
    for (int i = 0; i < 2; ++i) {
      map.allocate({&f.depth[i], nullptr, f.K, f.T_W_C[i]});
      map.integrate({&f.depth[i], nullptr, f.K, f.T_W_C[i]});
    }
    map.allocate({&f.depth[0], nullptr, f.K, f.T_W_C[0]});
    map.raycast(f.K, f.T_W_C[0], RaycastSettings{}, model);
    build_depth_pyramid(f.depth[1], f.K, 1, pyramid);
    T_W_C =
        f.T_W_C[1] * se3_exp((Vector6d() << 0.004, -0.003, 0.002, 0.003, 0.002, -0.004).finished());
  }
  IcpLevelData level() const {
    IcpLevelData data;
    data.depth_m = &pyramid.levels[0].depth_m;
    data.normals_C = &pyramid.levels[0].normals_C;
    data.K = pyramid.levels[0].K;
    data.model_points_W = &model.points_W;
    data.model_normals_W = &model.normals_W;
    data.K_model = model.K;
    data.T_W_V = model.T_W_C;
    return data;
  }
};

std::vector<IcpPassSettings> all_passes() {
  std::vector<IcpPassSettings> out;
  for (int points : {0, 1})
    for (int normals : {0, 1})
      for (float cos_gate : {-2.f, 0.9f}) {
        IcpPassSettings s;
        s.params = kf_icp_params{0.002f, cos_gate, points, normals};
        s.huber_delta_m = points ? 0.0f : 0.004f;
        out.push_back(s);
      }
  // The tracker's point weights (robust kernels, depth and Kinect-noise weights, folded into
  // the terms by shared/icp.h).
  for (int robust : {KF_ICP_ROBUST_HUBER, KF_ICP_ROBUST_TUKEY}) {
    IcpPassSettings s;
    s.params = kf_icp_params{0.002f, 0.9f, 1, robust == KF_ICP_ROBUST_TUKEY};
    s.params.robust_kernel = robust;
    s.params.robust_scale_m = 0.003f;
    s.params.noise_ref_depth_m = robust == KF_ICP_ROBUST_HUBER ? 1.0f : 0.f;
    s.params.depth_weight_near_m = 0.5f;
    s.params.depth_weight_far_m = robust == KF_ICP_ROBUST_TUKEY ? 3.0f : 0.f;
    out.push_back(s);
  }
  return out;
}

bool same_bits(float a, float b) {
  return std::memcmp(&a, &b, sizeof(float)) == 0;
}

bool same_bits(const NormalEquations& a, const NormalEquations& b) {
  return std::memcmp(a.H.data(), b.H.data(), sizeof(double) * 36) == 0 &&
         std::memcmp(a.g.data(), b.g.data(), sizeof(double) * 6) == 0 &&
         std::memcmp(&a.weighted_sq_residual, &b.weighted_sq_residual, sizeof(double)) == 0 &&
         std::memcmp(&a.sq_residual, &b.sq_residual, sizeof(double)) == 0 && a.count == b.count;
}

// Built once: the fusion and ray cast behind it are the slow part.
const IcpCase& icp_case() {
  static const IcpCase c;
  return c;
}

// Each test once per lane target.
class IcpParity : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};

TEST_P(IcpParity, PointTermsMatchTheSharedFunctionBitForBit) {
  KF_REQUIRE_FR1(test::fr1_frames());
  const IcpCase& c = icp_case();
  const IcpLevelData level = c.level();
  for (const IcpPassSettings& pass : all_passes()) {
    const IcpTermContext context(level, c.T_W_C, pass);
    IcpRowTerms fast, reference;
    long terms = 0, differing = 0;
    for (int y = 0; y < level.depth_m->height(); ++y) {
      context.row_terms(y, fast);
      context.row_terms_scalar(y, reference);
      ASSERT_EQ(fast.count, reference.count) << "row " << y;
      for (int k = 0; k < fast.count; ++k) {
        bool same = fast.x[k] == reference.x[k] && same_bits(fast.r[k], reference.r[k]) &&
                    same_bits(fast.w[k], reference.w[k]);
        for (int i = 0; i < 6; ++i) same = same && same_bits(fast.J[i][k], reference.J[i][k]);
        differing += !same;
      }
      terms += fast.count;
    }
    EXPECT_GT(terms, 20000) << "the comparison means something";
    EXPECT_EQ(differing, 0) << "points " << pass.params.interpolate_points << " normals "
                            << pass.params.interpolate_normals << " cos "
                            << pass.params.min_normal_cos;
  }
}

TEST_P(IcpParity, NormalEquationsMatchAOneTermAtATimeSum) {
  KF_REQUIRE_FR1(test::fr1_frames());
  const IcpCase& c = icp_case();
  const IcpLevelData level = c.level();
  CpuIcpBackend backend;
  for (const IcpPassSettings& pass : all_passes()) {
    const NormalEquations eq = backend.compute(level, c.T_W_C, pass);
    // The reference: every term through the shared function, summed in pixel order in double.
    const IcpTermContext context(level, c.T_W_C, pass);
    IcpRowTerms row;
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    double weighted_sq = 0, sq = 0;
    long count = 0;
    for (int y = 0; y < level.depth_m->height(); ++y) {
      context.row_terms_scalar(y, row);
      for (int k = 0; k < row.count; ++k) {
        Eigen::Matrix<double, 6, 1> J;
        for (int i = 0; i < 6; ++i) J(i) = row.J[i][k];
        const double w = row.w[k], r = row.r[k];
        H += w * J * J.transpose();
        g += w * J * r;
        weighted_sq += w * r * r;
        sq += r * r;
        ++count;
      }
    }
    ASSERT_GT(count, 20000);
    EXPECT_EQ(eq.count, count);
    EXPECT_LT((eq.H - H).norm(), 1e-10 * H.norm());
    EXPECT_LT((eq.g - g).norm(), 1e-10 * g.norm());
    EXPECT_NEAR(eq.weighted_sq_residual, weighted_sq, 1e-10 * weighted_sq);
    EXPECT_NEAR(eq.sq_residual, sq, 1e-10 * sq);
  }
}

// The lane sums of a row against the scalar partial-by-partial loop: the same bits, for rows of
// every length around the lane and partial counts.
TEST_P(IcpParity, RowSumsAreTheScalarSumsBitForBit) {
  KF_REQUIRE_FR1(test::fr1_frames());
  const IcpCase& c = icp_case();
  const IcpLevelData level = c.level();
  const IcpPassSettings pass = all_passes()[1];
  const IcpTermContext context(level, c.T_W_C, pass);
  IcpSums lanes, scalar;
  IcpRowTerms row;
  for (int y = 0; y < level.depth_m->height(); ++y) {
    context.row_terms_scalar(y, row);
    // Also shorter rows: the first y % 37 terms, zero-padded.
    if (y % 3 == 0) {
      const int keep = std::min(row.count, y % 37);
      for (int k = keep; k < row.count; ++k) {
        for (auto& j : row.J) j[k] = 0.f;
        row.r[k] = row.w[k] = 0.f;
      }
      row.count = keep;
    }
    lanes.add_row(row);
    scalar.add_row_scalar(row);
  }
  ASSERT_GT(scalar.count, 20000);
  EXPECT_EQ(std::memcmp(lanes.partial, scalar.partial, sizeof(lanes.partial)), 0);
  EXPECT_TRUE(same_bits(lanes.equations(), scalar.equations()));
}

// The whole reduction: the same bits on this target as on the scalar reference, for every pass,
// with the default thread count and with one thread.
TEST_P(IcpParity, NormalEquationsAreTheScalarOnesBitForBit) {
  KF_REQUIRE_FR1(test::fr1_frames());
  const IcpCase& c = icp_case();
  const IcpLevelData level = c.level();
  CpuIcpBackend backend;
  for (const IcpPassSettings& pass : all_passes()) {
    NormalEquations eq, one_thread, reference;
    {
      const test::ScopedSimdTarget target{GetParam()};  // (a scope's end selects "auto")
      eq = backend.compute(level, c.T_W_C, pass);
      const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
      one_thread = backend.compute(level, c.T_W_C, pass);
    }
    {
      const test::ScopedSimdTarget scalar{SimdTarget::kScalar};
      reference = backend.compute(level, c.T_W_C, pass);
    }
    ASSERT_GT(eq.count, 20000);
    EXPECT_TRUE(same_bits(eq, reference))
        << "points " << pass.params.interpolate_points << " normals "
        << pass.params.interpolate_normals << " cos " << pass.params.min_normal_cos;
    EXPECT_TRUE(same_bits(eq, one_thread));
  }
}

INSTANTIATE_TEST_SUITE_P(Simd, IcpParity, ::testing::ValuesIn(test::lane_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
