#pragma once
#include "knobfusion/backend/icp_backend.hpp"

namespace kf {

// Reduces over rows with TBB, accumulating in double per task.
class CpuIcpBackend final : public IcpBackend {
 public:
  std::string name() const override { return "cpu"; }
  NormalEquations compute(const IcpLevelData& level, const Pose& T_W_C,
                          const IcpPassSettings& settings) override;
  // Rows in a fixed tree as compute's; each row range sums in double (photometric_equations).
  NormalEquations compute_photometric(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params) override;
};

}  // namespace kf
