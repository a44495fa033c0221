#pragma once
#include <tbb/enumerable_thread_specific.h>

#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"
#include "knobfusion/backend/cpu/cpu_photometric_terms.hpp"
#include "knobfusion/backend/icp_backend.hpp"

namespace kf {

// Reduces over rows with TBB, accumulating in double per task.
class CpuIcpBackend final : public IcpBackend {
 public:
  std::string name() const override { return "cpu"; }
  NormalEquations compute(const IcpLevelData& level, const Pose& T_W_C,
                          const IcpPassSettings& settings) override;
  // The same reduction over the photometric terms (cpu_photometric_terms.hpp), weight 1.
  NormalEquations compute_photometric(const PhotometricLevelData& level, const Pose& T_W_C,
                                      const kf_photometric_params& params) override;

 private:
  PhotometricPoints photometric_points_;  // the level's, kept over its iterations
  // One row buffer per thread, kept over calls: a fresh one per task cost an allocation and
  // the zeroing of 9 arrays (a row's terms are rewritten before they are read).
  tbb::enumerable_thread_specific<IcpRowTerms> row_buffers_;
};

}  // namespace kf
