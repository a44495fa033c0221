// The ICP reduction on the CPU: per row, the point terms of cpu_icp_terms.hpp (shared/icp.h's
// kf_icp_point_term, bit for bit), then their sums (cpu_icp_sums.hpp) in a layout that does not
// depend on the lane count, over rows split and joined in a fixed tree (TBB's deterministic
// reduce): the same bits on every SIMD target, for any thread count. Only the order of the
// additions differs from a one-term-at-a-time sum: they agree to double rounding.
#include "knobfusion/backend/cpu/cpu_icp_backend.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "knobfusion/backend/cpu/cpu_icp_sums.hpp"
#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"
#include "knobfusion/backend/cpu/cpu_photometric_terms.hpp"

namespace kf {

namespace {

// The rows' terms (context.row_terms: ICP's or the photometric ones) summed in IcpSums over
// rows split and joined in a fixed tree.
template <class Context>
NormalEquations reduce_rows(const Context& context, int width, int height,
                            tbb::enumerable_thread_specific<IcpRowTerms>& row_buffers) {
  const IcpSums total = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<int>(0, height, icp_row_grain(width)), IcpSums{},
      [&](const tbb::blocked_range<int>& rows, IcpSums sums) {
        IcpRowTerms& row = row_buffers.local();  // a task runs its rows without yielding
        for (int y = rows.begin(); y < rows.end(); ++y) {
          context.row_terms(y, row);
          sums.add_row(row);
        }
        return sums;
      },
      [](IcpSums a, const IcpSums& b) {
        a.merge(b);
        return a;
      });
  return total.equations();
}

}  // namespace

NormalEquations CpuIcpBackend::compute(const IcpLevelData& level, const Pose& T_W_C,
                                       const IcpPassSettings& settings) {
  return reduce_rows(IcpTermContext(level, T_W_C, settings), level.depth_m->width(),
                     level.depth_m->height(), row_buffers_);
}

NormalEquations CpuIcpBackend::compute_photometric(const PhotometricLevelData& level,
                                                   const Pose& T_W_C,
                                                   const kf_photometric_params& params) {
  return reduce_rows(PhotometricTermContext(level, T_W_C, params, &photometric_points_),
                     level.depth_m->width(), level.depth_m->height(), row_buffers_);
}

}  // namespace kf
