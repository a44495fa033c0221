/* Macros every kernel uses: loop unrolling from a knob value, FPGA-only attributes, the
 * compile-time image size of HardcodeSize. Knob values arrive as -DKF_<KNOB>=<value>. */
#ifndef KF_KERNEL_COMMON_H
#define KF_KERNEL_COMMON_H

/* Same arithmetic as the C++ build (-ffp-contract=off): no fused multiply-add contraction. */
#pragma OPENCL FP_CONTRACT OFF

#define KF_STR_(x) #x
#define KF_STR(x) KF_STR_(x)
/* #pragma unroll N with N from a knob. */
#define KF_UNROLL(n) _Pragma(KF_STR(unroll n))

/* The Intel FPGA SDK's attributes, only for that compiler (which predefines INTELFPGA_CL /
 * ALTERA_CL; the host passes KF_INTEL_FPGA when it builds for such a device). */
#if defined(KF_INTEL_FPGA) || defined(INTELFPGA_CL) || defined(ALTERA_CL)
#define KF_FPGA 1
#define KF_ATTR_WG_SIZE(x) __attribute__((reqd_work_group_size((x), 1, 1)))
#define KF_ATTR_COMPUTE_UNITS(n) __attribute__((num_compute_units(n)))
#define KF_ATTR_SIMD(n) __attribute__((num_simd_work_items(n)))
#define KF_ATTR_SINGLE_WI __attribute__((max_global_work_dim(0)))
#else
#define KF_FPGA 0
#define KF_ATTR_WG_SIZE(x)
#define KF_ATTR_COMPUTE_UNITS(n)
#define KF_ATTR_SIMD(n)
#define KF_ATTR_SINGLE_WI
#endif

#endif /* KF_KERNEL_COMMON_H */
