#pragma once
// ICP's per-pixel terms and their reduction on an OpenCL device (icp.cl): the level's images are
// uploaded once per level (IcpLevelData::data_version), each iteration runs one kernel and
// reads back the partial sums (30 floats per work-group), which the host adds in double.
#include <memory>

#include "knobfusion/backend/icp_backend.hpp"
#include "knobfusion/backend/opencl/cl_device.hpp"
#include "knobfusion/backend/opencl/knobs/knob_set.hpp"

namespace kf {

class OpenClIcpBackend final : public IcpBackend {
 public:
  // Throws kf::Error naming the broken rule or device limit, or the build failure.
  OpenClIcpBackend(std::shared_ptr<ClDevice> device, KnobSet knobs, int width, int height);

  std::string name() const override { return "opencl"; }
  NormalEquations compute(const IcpLevelData& level, const Pose& T_W_C,
                          const IcpPassSettings& settings) override;
  NormalEquations compute_photometric(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params) override;

  double last_kernel_ms() const { return last_kernel_ms_; }
  KernelReport kernel_report() override;
  const KnobSet& knobs() const { return knobs_; }

 private:
  void upload(const IcpLevelData& level);
  void upload(const PhotometricLevelData& level);
  const BuiltProgram& program();
  cl::Kernel& kernel();
  cl::Kernel& photometric_kernel();
  std::size_t groups_for(std::size_t pixels) const;
  // Runs `k` over `pixels` as the knobs say and adds its partials in double.
  NormalEquations reduce(cl::Kernel& k, std::size_t pixels, std::vector<double>& launches_ms);

  std::shared_ptr<ClDevice> device_;
  KnobSet knobs_;
  int width_, height_;
  cl::Buffer depth_, depth_normals_, model_points_, model_normals_, partials_;
  cl::Buffer photo_depth_, intensity_, intensity_V_, grad_x_V_, grad_y_V_;
  std::size_t max_groups_ = 1;  // the most a level gets (groups_for)
  std::uint64_t uploaded_version_ = 0, photo_uploaded_version_ = 0;
  const BuiltProgram* program_ = nullptr;
  cl::Kernel kernel_, photometric_kernel_;
  double last_kernel_ms_ = 0;
  std::vector<double> launches_ms_, photometric_launches_ms_;
};

}  // namespace kf
