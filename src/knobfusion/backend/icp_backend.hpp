#pragma once
// The tracking reductions behind one interface: for one pyramid level, the point-to-plane normal
// equations (6x6 Hessian, gradient, residual sum, match count) at an estimate, and the
// photometric ones (shared/photometric.h) in the same parameterisation.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "knobfusion/backend/kernel_report.hpp"
#include "knobfusion/backend/raycast_types.hpp"
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/shared/icp.h"
#include "knobfusion/shared/photometric.h"

namespace kf {

struct NormalEquations {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();  // sum w J^T J
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();  // sum w J^T r
  double weighted_sq_residual = 0;                                      // sum w r^2
  double sq_residual = 0;  // sum r^2 (unweighted, for reporting)
  long count = 0;          // accepted matches

  // The system of both sets of terms (each term counted once).
  NormalEquations& operator+=(const NormalEquations& other) {
    H += other.H;
    g += other.g;
    weighted_sq_residual += other.weighted_sq_residual;
    sq_residual += other.sq_residual;
    count += other.count;
    return *this;
  }
};

// One level's inputs: the frame's depth (and normals) and the model maps cast from view V.
struct IcpLevelData {
  const DepthImage* depth_m = nullptr;
  const Image<Float4>* normals_C = nullptr;  // may be null: no normal gate
  PinholeIntrinsics K;
  const Image<Float4>* model_points_W = nullptr;
  const Image<Float4>* model_normals_W = nullptr;
  PinholeIntrinsics K_model;
  Pose T_W_V = Pose::Identity();  // pose the model maps were cast from
  // Changes whenever the images above change (a new frame or level); device backends upload
  // them only when it does. 0: unknown, upload every call.
  std::uint64_t data_version = 0;
};

// One level's photometric inputs: the frame's depth and intensity (camera K) and a reference
// view V (pose T_W_V, camera K_V): its intensity and gradients (tracking/intensity_pyramid.hpp;
// -1 = no intensity).
struct PhotometricLevelData {
  const DepthImage* depth_m = nullptr;
  const Image<float>* intensity = nullptr;
  PinholeIntrinsics K;
  const Image<float>* intensity_V = nullptr;
  const Image<float>* grad_x_V = nullptr;
  const Image<float>* grad_y_V = nullptr;
  PinholeIntrinsics K_V;
  Pose T_W_V = Pose::Identity();
  std::uint64_t data_version = 0;  // as IcpLevelData's
};

struct IcpPassSettings {
  kf_icp_params params{0.01f, -2.f, 1, 1};
  float huber_delta_m = 0.0f;  // <= 0: plain least squares
  bool rotation_only = false;  // backends may skip translation terms (paper: Branch)
};

class IcpBackend {
 public:
  virtual ~IcpBackend() = default;
  virtual std::string name() const = 0;
  // Normal equations at estimate T_W_C. With rotation_only, entries outside the rotation block
  // are unspecified (a backend may skip them).
  virtual NormalEquations compute(const IcpLevelData& level, const Pose& T_W_C,
                                  const IcpPassSettings& settings) = 0;
  // The photometric normal equations at estimate T_W_C (all 6 DoF; count = terms).
  virtual NormalEquations compute_photometric(const PhotometricLevelData& level, const Pose& T_W_C,
                                              const kf_photometric_params& params) = 0;
  // Device time of every kernel launch so far, and the kernel's cost (empty on the CPU).
  virtual KernelReport kernel_report() { return {}; }
};

}  // namespace kf
