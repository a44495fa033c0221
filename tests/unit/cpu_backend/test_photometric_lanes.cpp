// The CPU photometric reduction on every SIMD target this machine runs: its terms against
// shared/photometric.h's kf_photometric_term (bit for bit, every pixel), its normal equations the
// same bits as the scalar target's (any thread count) and, to double rounding, the one-term-at-
// a-time reference (backend/photometric_equations). Real images: frames 0 and 4 of fr1/xyz, the
// second aligned from a perturbed ground-truth pose to the first.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstring>

#include "fr1_frames.hpp"
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/cpu/cpu_photometric_terms.hpp"
#include "knobfusion/backend/photometric_equations.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/tracking/intensity_pyramid.hpp"
#include "simd_targets.hpp"

namespace kf {
namespace {

struct PhotometricCase {
  const test::Fr1Frames& frames = test::fr1_frames();
  IntensityPyramid reference, frame;
  Pose T_W_C;

  PhotometricCase() {
    if (frames.depth.size() < 2) return;
    build_intensity_pyramid(frames.color[0], 2, reference, true, 0.02f);
    build_intensity_pyramid(frames.color[1], 2, frame, true, 0.02f);
    T_W_C = frames.T_W_C[1] *
            se3_exp((Vector6d() << 0.003, -0.004, 0.002, -0.002, 0.003, 0.001).finished());
  }
  PhotometricLevelData level() const {
    PhotometricLevelData data;
    data.depth_m = &frames.depth[1];
    data.intensity = &frame.levels[0].selected;
    data.K = frames.K;
    data.intensity_V = &reference.levels[0].intensity;
    data.grad_x_V = &reference.levels[0].grad_x;
    data.grad_y_V = &reference.levels[0].grad_y;
    data.K_V = frames.K;
    data.T_W_V = frames.T_W_C[0];
    return data;
  }
};

const PhotometricCase& photometric_case() {
  static const PhotometricCase c;
  return c;
}

#define KF_REQUIRE_CASE(c) KF_REQUIRE_FR1((c).frames)

bool same_bits(float a, float b) {
  return std::memcmp(&a, &b, sizeof(float)) == 0;
}

bool same_bits(const NormalEquations& a, const NormalEquations& b) {
  return std::memcmp(a.H.data(), b.H.data(), sizeof(double) * 36) == 0 &&
         std::memcmp(a.g.data(), b.g.data(), sizeof(double) * 6) == 0 &&
         std::memcmp(&a.sq_residual, &b.sq_residual, sizeof(double)) == 0 && a.count == b.count;
}

// Gates that drop some terms (residual, gradient) and gates that drop none; Huber weights off
// and on (at 0.01 most terms are weighted).
std::vector<kf_photometric_params> all_params() {
  return {{0.3f, 0.0004f, 0.0f},
          {0.05f, 0.0f, 0.0f},
          {2.0f, 0.01f, 0.0f},
          {0.3f, 0.0004f, 0.01f},
          {2.0f, 0.0f, 0.05f}};
}

class PhotometricLanes : public ::testing::TestWithParam<SimdTarget> {
 protected:
  test::ScopedSimdTarget target_{GetParam()};
};

TEST_P(PhotometricLanes, TermsMatchTheSharedFunctionBitForBit) {
  const PhotometricCase& c = photometric_case();
  KF_REQUIRE_CASE(c);
  for (const kf_photometric_params& params : all_params()) {
    const PhotometricTermContext context(c.level(), c.T_W_C, params);
    IcpRowTerms fast, reference;
    long terms = 0, differing = 0;
    for (int y = 0; y < c.frames.K.height; ++y) {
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
    EXPECT_GT(terms, 1000) << "the comparison means something";
    EXPECT_EQ(differing, 0) << "max residual " << params.max_abs_residual;
  }
}

TEST_P(PhotometricLanes, NormalEquationsAreTheScalarOnesAndTheReferences) {
  const PhotometricCase& c = photometric_case();
  KF_REQUIRE_CASE(c);
  CpuIcpBackend backend;
  for (const kf_photometric_params& params : all_params()) {
    NormalEquations eq, one_thread, scalar;
    {
      const test::ScopedSimdTarget target{GetParam()};
      eq = backend.compute_photometric(c.level(), c.T_W_C, params);
      const tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
      one_thread = backend.compute_photometric(c.level(), c.T_W_C, params);
    }
    {
      const test::ScopedSimdTarget target{SimdTarget::kScalar};
      scalar = backend.compute_photometric(c.level(), c.T_W_C, params);
    }
    const NormalEquations reference = photometric_equations(c.level(), c.T_W_C, params);
    ASSERT_GT(eq.count, 1000);
    EXPECT_TRUE(same_bits(eq, scalar));
    EXPECT_TRUE(same_bits(eq, one_thread));
    EXPECT_EQ(eq.count, reference.count);
    EXPECT_LT((eq.H - reference.H).norm(), 1e-10 * reference.H.norm());
    EXPECT_LT((eq.g - reference.g).norm(), 1e-10 * reference.g.norm());
    EXPECT_NEAR(eq.sq_residual, reference.sq_residual, 1e-10 * reference.sq_residual);
  }
}

// The backend keeps a level's candidate points over its iterations (PhotometricPoints, keyed on
// data_version): a new pose with the same version, and a new level with a new version, give the
// equations a new backend computes.
TEST_P(PhotometricLanes, KeptPointsGiveTheEquationsOfFreshOnes) {
  const PhotometricCase& c = photometric_case();
  KF_REQUIRE_CASE(c);
  const kf_photometric_params params = all_params()[0];
  const auto fresh = [&](PhotometricLevelData level, const Pose& T_W_C) {
    level.data_version = 0;  // unknown: gathered again
    return CpuIcpBackend().compute_photometric(level, T_W_C, params);
  };
  CpuIcpBackend backend;
  PhotometricLevelData level = c.level();
  level.data_version = 7;
  const Pose moved = c.T_W_C * se3_exp((Vector6d() << 0.001, 0, 0, 0, 0.002, 0).finished());
  for (const Pose& T_W_C : {c.T_W_C, moved, c.T_W_C})
    EXPECT_TRUE(same_bits(backend.compute_photometric(level, T_W_C, params), fresh(level, T_W_C)));
  PhotometricLevelData other = level;  // another frame's depth: other candidate points
  other.depth_m = &c.frames.depth[0];
  other.data_version = 8;
  const NormalEquations other_eq = backend.compute_photometric(other, c.T_W_C, params);
  EXPECT_TRUE(same_bits(other_eq, fresh(other, c.T_W_C)));
  EXPECT_FALSE(same_bits(other_eq, fresh(level, c.T_W_C))) << "the two levels differ";
}

TEST(PhotometricLanes, ImagesOfTheWrongSizeAreRefused) {
  const PhotometricCase& c = photometric_case();
  KF_REQUIRE_CASE(c);
  PhotometricLevelData level = c.level();
  level.intensity = &c.frame.levels[1].selected;  // half the size
  EXPECT_THROW(PhotometricTermContext(level, c.T_W_C, all_params()[0]), kf::Error);
  EXPECT_THROW(photometric_equations(level, c.T_W_C, all_params()[0]), kf::Error);
}

INSTANTIATE_TEST_SUITE_P(Simd, PhotometricLanes, ::testing::ValuesIn(test::lane_simd_targets()),
                         test::SimdTargetParamName);

}  // namespace
}  // namespace kf
