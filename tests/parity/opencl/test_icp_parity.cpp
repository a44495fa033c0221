// ICP normal equations on the OpenCL device against the CPU backend's, for a stratified sample
// of the valid knob sets, on the synthetic scene and fr1/xyz, full 6-DoF and rotation-only
// passes: the same matches, and sums equal within float accumulation error. The photometric
// system (icp.cl's photometric_terms, the same program) likewise, and the CPU backend's against
// the row-order reference.
#include <gtest/gtest.h>

#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"
#include "knobfusion/backend/opencl/opencl_icp_backend.hpp"
#include "knobfusion/backend/photometric_equations.hpp"
#include "knobfusion/tracking/depth_pyramid.hpp"
#include "knobfusion/tracking/intensity_pyramid.hpp"
#include "parity_fixture.hpp"

namespace kf {
namespace {

struct IcpCase {
  RaycastResult model;
  DepthPyramid pyramid;
  Pose T_estimate;
  std::vector<Image<Float4>> model_points, model_normals;  // per level, [0] unused
};

// The model cast from the scene's view; the frame is the view's depth, tracked from a pose
// a little off the truth (so residuals are not all zero).
const IcpCase& icp_case(const test::ParityScene& scene) {
  static std::map<std::string, std::unique_ptr<IcpCase>> cache;
  auto& slot = cache[scene.name];
  if (!slot) {
    slot = std::make_unique<IcpCase>();
    CpuMapBackend map(test::parity_map_config());
    test::fuse_scene(map, scene);
    map.select_visible(scene.K, scene.view.T_W_C);
    map.raycast(scene.K, scene.view.T_W_C, RaycastSettings{}, slot->model);
    build_depth_pyramid(scene.view.depth, scene.K, 3, slot->pyramid);
    Vector6d xi;
    xi << 0.004, -0.003, 0.005, 0.002, -0.003, 0.001;
    slot->T_estimate = scene.view.T_W_C * se3_exp(xi);
    slot->model_points.resize(3);
    slot->model_normals.resize(3);
    for (int l = 1; l < 3; ++l) {
      slot->model_points[l] =
          downsample_with_holes(l == 1 ? slot->model.points_W : slot->model_points[l - 1], false);
      slot->model_normals[l] =
          downsample_with_holes(l == 1 ? slot->model.normals_W : slot->model_normals[l - 1], true);
    }
  }
  return *slot;
}

IcpLevelData level_data(const IcpCase& c, int level, std::uint64_t version) {
  IcpLevelData d;
  d.depth_m = &c.pyramid.levels[level].depth_m;
  d.normals_C = &c.pyramid.levels[level].normals_C;
  d.K = c.pyramid.levels[level].K;
  d.model_points_W = level == 0 ? &c.model.points_W : &c.model_points[level];
  d.model_normals_W = level == 0 ? &c.model.normals_W : &c.model_normals[level];
  d.K_model = level == 0 ? c.model.K : c.model.K.downsampled(1 << level);
  d.T_W_V = c.model.T_W_C;
  d.data_version = version;
  return d;
}

// |a - b| relative to the largest entry of a. A design with one float running sum over ~70k
// pixels (use_wi = 0 without a shift register) loses up to ~5e-4 of that entry (measured 4.4e-4
// on fr1/xyz): the tolerance is float accumulation error, 1e-3; the CPU sums in double.
constexpr double kSumTolerance = 1e-3;

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(a.cwiseAbs().maxCoeff(), 1e-12);
}

class IcpParity : public ::testing::TestWithParam<KnobSet> {};

TEST_P(IcpParity, NormalEquationsMatchTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  const KnobSet& knobs = GetParam();
  std::uint64_t version = 1;
  for (const test::ParityScene* scene : test::parity_scenes()) {
    const IcpCase& c = icp_case(*scene);
    OpenClIcpBackend device(test::parity_device(), knobs, scene->K.width, scene->K.height);
    CpuIcpBackend cpu;
    for (int level : {0, 2}) {
      for (bool rotation_only : {false, true}) {
        IcpPassSettings pass;
        pass.params.dist_sq_threshold_m2 = 0.01f;
        pass.params.min_normal_cos = 0.7f;
        pass.params.interpolate_points = knobs.get("point_interpolation");
        pass.params.interpolate_normals = knobs.get("normal_interpolation");
        pass.huber_delta_m = 0.01f;
        if (level == 2) {  // the tracker's own weights, folded into the point terms instead
          pass.huber_delta_m = 0.f;
          pass.params.robust_kernel = KF_ICP_ROBUST_TUKEY;
          pass.params.robust_scale_m = 0.02f;
          pass.params.depth_weight_near_m = 0.5f;
          pass.params.depth_weight_far_m = 4.f;
          pass.params.noise_ref_depth_m = 1.5f;
        }
        pass.rotation_only = rotation_only;
        const IcpLevelData data = level_data(c, level, version++);
        const NormalEquations a = cpu.compute(data, c.T_estimate, pass);
        const NormalEquations b = device.compute(data, c.T_estimate, pass);
        const std::string where =
            scene->name + " level " + std::to_string(level) + (rotation_only ? " rot" : " full");
        ASSERT_GT(a.count, 100) << where;
        EXPECT_EQ(a.count, b.count) << where;
        const bool partial = rotation_only && knobs.get("branch") == 1;
        if (partial) {
          EXPECT_LT(relative_error(a.H.block<3, 3>(3, 3), b.H.block<3, 3>(3, 3)), kSumTolerance)
              << where;
          EXPECT_LT(relative_error(a.g.tail<3>(), b.g.tail<3>()), kSumTolerance) << where;
          const double skipped = b.H.block<3, 3>(0, 0).cwiseAbs().maxCoeff();
          EXPECT_EQ(skipped, 0.0) << where << ": skipped terms are zero";
        } else {
          EXPECT_LT(relative_error(a.H, b.H), kSumTolerance) << where;
          EXPECT_LT(relative_error(a.g, b.g), kSumTolerance) << where;
        }
        EXPECT_NEAR(a.weighted_sq_residual, b.weighted_sq_residual,
                    kSumTolerance * a.weighted_sq_residual)
            << where;
      }
    }
  }
}

// The scene's frame with parity_color's pattern as its intensity, against the same pattern
// seen from the cast view: arbitrary residuals, but every term of the kernel exercised.
struct PhotometricCase {
  IntensityPyramid intensity;
};

const PhotometricCase& photometric_case(const test::ParityScene& scene) {
  static std::map<std::string, std::unique_ptr<PhotometricCase>> cache;
  auto& slot = cache[scene.name];
  if (!slot) {
    slot = std::make_unique<PhotometricCase>();
    build_intensity_pyramid(test::parity_color(scene.K), 3, slot->intensity, true);
  }
  return *slot;
}

PhotometricLevelData photometric_data(const IcpCase& c, const PhotometricCase& p, int level,
                                      std::uint64_t version) {
  PhotometricLevelData d;
  d.depth_m = &c.pyramid.levels[level].depth_m;
  d.intensity = &p.intensity.levels[level].intensity;
  d.K = c.pyramid.levels[level].K;
  d.intensity_V = &p.intensity.levels[level].intensity;
  d.grad_x_V = &p.intensity.levels[level].grad_x;
  d.grad_y_V = &p.intensity.levels[level].grad_y;
  d.K_V = d.K;
  d.T_W_V = c.model.T_W_C;
  d.data_version = version;
  return d;
}

TEST_P(IcpParity, PhotometricEquationsMatchTheCpuBackend) {
  KF_REQUIRE_OPENCL();
  const KnobSet& knobs = GetParam();
  std::uint64_t version = 1;
  for (const test::ParityScene* scene : test::parity_scenes()) {
    const IcpCase& c = icp_case(*scene);
    const PhotometricCase& p = photometric_case(*scene);
    OpenClIcpBackend device(test::parity_device(), knobs, scene->K.width, scene->K.height);
    CpuIcpBackend cpu;
    for (int level : {0, 2}) {
      // Level 2 with Huber weights on.
      const kf_photometric_params params{level == 0 ? 0.3f : 2.0f, level == 0 ? 1e-4f : 0.f,
                                         level == 0 ? 0.f : 0.02f};
      const PhotometricLevelData data = photometric_data(c, p, level, version++);
      const NormalEquations reference = photometric_equations(data, c.T_estimate, params);
      const NormalEquations a = cpu.compute_photometric(data, c.T_estimate, params);
      const NormalEquations b = device.compute_photometric(data, c.T_estimate, params);
      const std::string where = scene->name + " level " + std::to_string(level);
      ASSERT_GT(a.count, 100) << where;
      // The CPU backend (its lanes) adds the same terms in another order.
      EXPECT_EQ(a.count, reference.count) << where;
      EXPECT_LT(relative_error(a.H, reference.H), 1e-12) << where;  // double rounding
      EXPECT_LT(relative_error(a.g, reference.g), 1e-12) << where;
      EXPECT_EQ(a.count, b.count) << where;
      EXPECT_LT(relative_error(a.H, b.H), kSumTolerance) << where;
      EXPECT_LT(relative_error(a.g, b.g), kSumTolerance) << where;
      EXPECT_NEAR(a.sq_residual, b.sq_residual, kSumTolerance * a.sq_residual) << where;
    }
  }
}

std::string knob_name(const ::testing::TestParamInfo<KnobSet>& info) {
  return info.param.hash_hex();
}

INSTANTIATE_TEST_SUITE_P(Sample, IcpParity,
                         ::testing::ValuesIn(test::runnable_stratified_knob_sets(KernelKind::kIcp,
                                                                                 50, 1)),
                         knob_name);

// The vector pixel loop (pixel_vector), which the stratified sample reaches only a few times:
// both widths, nearest and bilinear lookups, the rotation-only branch, one work-item and
// work-groups (a group's last step runs past the image's end).
std::vector<KnobSet> pixel_vector_forms() {
  return test::parsed_knob_sets(
      KernelKind::kIcp,
      {"pixel_vector=16,use_wi=1,wg_size=32,point_interpolation=1,normal_interpolation=1",
       "pixel_vector=8,use_wi=1,wg_size=64,point_interpolation=0,normal_interpolation=0,branch=1",
       "pixel_vector=16,use_wi=0,point_interpolation=1,normal_interpolation=0,hessian_unroll=0,"
       "nabla_sumtype=loop,hessian_sumtype=loop"});
}

INSTANTIATE_TEST_SUITE_P(PixelVector, IcpParity, ::testing::ValuesIn(pixel_vector_forms()),
                         knob_name);

}  // namespace
}  // namespace kf
