// IcpSums (cpu_icp_sums.hpp): the row sums of the ICP normal equations in Highway lanes of
// doubles, kIcpSumPartials / Lanes vectors per quantity, or partial by partial in plain C++,
// with the same additions per partial (explicit Mul then Add, no contraction: -ffp-contract=off).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "knobfusion/backend/cpu/cpu_icp_sums.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "knobfusion/backend/cpu/cpu_icp_sums.hpp"

HWY_BEFORE_NAMESPACE();
namespace kf::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Adds row's terms to partial (IcpSums::partial, [29][kIcpSumPartials]). Vector v of a quantity
// holds partials v * Lanes .. v * Lanes + Lanes - 1, so its lanes add the terms k with
// k mod kIcpSumPartials in that range, in row order, as the scalar loop does.
void AddRowLanes(const IcpRowTerms& row, double* partial) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;  // as many floats, promoted
  using VD = hn::Vec<decltype(dd)>;
  constexpr int kQ = IcpSums::kQuantities;
  const int lanes = static_cast<int>(hn::Lanes(dd));
  const int end = (row.count + kIcpSumPartials - 1) / kIcpSumPartials * kIcpSumPartials;
  for (int v = 0; v < kIcpSumPartials; v += lanes) {
    VD acc[kQ];
    for (int q = 0; q < kQ; ++q) acc[q] = hn::Load(dd, partial + q * kIcpSumPartials + v);
    for (int k = v; k < end; k += kIcpSumPartials) {
      VD J[6];
      for (int i = 0; i < 6; ++i) J[i] = hn::PromoteTo(dd, hn::LoadU(df, row.J[i].data() + k));
      const VD r = hn::PromoteTo(dd, hn::LoadU(df, row.r.data() + k));
      const VD w = hn::PromoteTo(dd, hn::LoadU(df, row.w.data() + k));
      int q = 0;
      for (int i = 0; i < 6; ++i) {
        const VD wj = hn::Mul(w, J[i]);
        for (int j = 0; j <= i; ++j) acc[q] = hn::Add(acc[q], hn::Mul(wj, J[j])), ++q;
        acc[21 + i] = hn::Add(acc[21 + i], hn::Mul(wj, r));
      }
      acc[27] = hn::Add(acc[27], hn::Mul(hn::Mul(w, r), r));
      acc[28] = hn::Add(acc[28], hn::Mul(r, r));
    }
    for (int q = 0; q < kQ; ++q) hn::Store(acc[q], dd, partial + q * kIcpSumPartials + v);
  }
}

}  // namespace kf::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include "knobfusion/core/simd_target.hpp"

namespace kf {

HWY_EXPORT(AddRowLanes);

void IcpSums::add_row(const IcpRowTerms& row) {
  if (simd_use_scalar()) {
    add_row_scalar(row);
    return;
  }
  HWY_DYNAMIC_DISPATCH(AddRowLanes)(row, &partial[0][0]);
  count += row.count;
}

void IcpSums::add_row_scalar(const IcpRowTerms& row) {
  const int end = (row.count + kIcpSumPartials - 1) / kIcpSumPartials * kIcpSumPartials;
  for (int p = 0; p < kIcpSumPartials; ++p)
    for (int k = p; k < end; k += kIcpSumPartials) {
      double J[6];
      for (int i = 0; i < 6; ++i) J[i] = static_cast<double>(row.J[i][k]);
      const double r = row.r[k], w = row.w[k];
      int q = 0;
      for (int i = 0; i < 6; ++i) {
        const double wj = w * J[i];
        for (int j = 0; j <= i; ++j) partial[q++][p] += wj * J[j];
        partial[21 + i][p] += wj * r;
      }
      partial[27][p] += w * r * r;
      partial[28][p] += r * r;
    }
  count += row.count;
}

void IcpSums::merge(const IcpSums& other) {
  for (int q = 0; q < kQuantities; ++q)
    for (int p = 0; p < kIcpSumPartials; ++p) partial[q][p] += other.partial[q][p];
  count += other.count;
}

NormalEquations IcpSums::equations() const {
  const auto sum = [&](int q) {
    double s = 0;
    for (int p = 0; p < kIcpSumPartials; ++p) s += partial[q][p];
    return s;
  };
  NormalEquations out;
  int q = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j <= i; ++j) {
      out.H(i, j) = sum(q++);
      out.H(j, i) = out.H(i, j);
    }
    out.g(i) = sum(21 + i);
  }
  out.weighted_sq_residual = sum(27);
  out.sq_residual = sum(28);
  out.count = count;
  return out;
}

}  // namespace kf

#endif  // HWY_ONCE
