#pragma once
// The sums of the ICP normal equations over point terms (cpu_icp_terms.hpp): w J^T J (its 21
// unique entries), w J^T r, w r^2 and r^2, in double, with a summation layout that does not
// depend on the lane count. Term k of a row adds into partial sum k mod kIcpSumPartials of each
// quantity (terms in row order), the partials of two row ranges add partial by partial, and
// only the end adds the partials in a fixed order. Each partial sees the same additions on
// every target, Highway's lanes (any count; a vector holds consecutive partials) and the
// scalar loop alike, so every target gives the same bits and the same trajectory.
#include "knobfusion/backend/cpu/cpu_icp_terms.hpp"
#include "knobfusion/backend/icp_backend.hpp"

namespace kf {

inline constexpr int kIcpSumPartials = 16;  // a multiple of every target's double lane count
static_assert(kIcpTermPadding >= kIcpSumPartials && kIcpTermPadding % kIcpSumPartials == 0);

struct IcpSums {
  // Quantity q: 0..20 the lower triangle of H row by row, 21..26 g, 27 w r^2, 28 r^2.
  static constexpr int kQuantities = 29;
  alignas(64) double partial[kQuantities][kIcpSumPartials] = {};
  long count = 0;

  // Adds the terms of one row (read in whole groups of kIcpSumPartials: the zero padding adds
  // the same zeros on every target): the lane code, or add_row_scalar for KF_SIMD=scalar.
  void add_row(const IcpRowTerms& row);
  // The same, one partial at a time in plain C++ (the reference).
  void add_row_scalar(const IcpRowTerms& row);
  void merge(const IcpSums& other);
  // The partials added in index order.
  NormalEquations equations() const;
};

}  // namespace kf
