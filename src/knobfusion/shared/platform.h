/* The C / OpenCL-C common subset that every file of shared/ is written in.
 *
 * shared/ holds the per-element math (hashing, projection, TSDF update, ray step, ICP
 * residual) once, for the CPU backend (compiled as C++) and the OpenCL kernels (compiled by
 * the device's OpenCL C compiler) alike, in the manner of InfiniTAM's *_Shared.h headers.
 * Rules: plain structs of scalars (no OpenCL vector types in buffers: float3 is 16-byte aligned
 * there), value semantics where a function would otherwise need a pointer into an unknown
 * address space, and KF_GLOBAL on pointers into device buffers. */
#ifndef KF_SHARED_PLATFORM_H
#define KF_SHARED_PLATFORM_H

#ifdef __OPENCL_C_VERSION__
/* The C++ build compiles shared/ with -ffp-contract=off; without this the device compiler may
 * fuse a*b+c into one rounding and the two backends would disagree in the last bit (and, through
 * the nearest-pixel rounding of a projection, by whole voxels). */
#pragma OPENCL FP_CONTRACT OFF
#define KF_OPENCL 1
#define KF_GLOBAL __global
#define KF_LOCAL __local
#define KF_CONSTANT __constant
/* always_inline: PoCL's LLVM otherwise keeps a kernel's helpers as calls per work-item (the
 * work-group function duplicates every call site), which blocks inlining of the per-voxel math
 * and costs 1.5-2.5x in Depth Fusion (docs/benchmarks.md). */
#define KF_FN inline __attribute__((always_inline))
typedef uchar kf_uchar;
typedef ushort kf_ushort;
typedef uint kf_uint;
typedef ulong kf_ulong;
#define KF_SQRT(x) sqrt(x)
#define KF_FABS(x) fabs(x)
#define KF_FLOOR(x) floor(x)
#define KF_FMIN(a, b) fmin((a), (b))
#define KF_FMAX(a, b) fmax((a), (b))
#else
#include <math.h>
#include <stdint.h>
#define KF_GLOBAL
#define KF_LOCAL
#define KF_CONSTANT
#define KF_FN static inline
typedef unsigned char kf_uchar;
typedef unsigned short kf_ushort;
typedef unsigned int kf_uint;
typedef uint64_t kf_ulong;
#define KF_SQRT(x) sqrtf(x)
#define KF_FABS(x) fabsf(x)
#define KF_FLOOR(x) floorf(x)
/* fminf / fmaxf exactly as glibc returns them (a NaN operand loses; on a tie, +0 vs -0
 * included, the second operand), but inline: GCC calls libm for fminf unless
 * -ffinite-math-only, and they sit in the inner loops of fusion and ray casting. */
static inline float kf_host_fmin(float a, float b) {
  return (a < b || b != b) ? a : b;
}
static inline float kf_host_fmax(float a, float b) {
  return (a > b || b != b) ? a : b;
}
#define KF_FMIN(a, b) kf_host_fmin((a), (b))
#define KF_FMAX(a, b) kf_host_fmax((a), (b))
#endif

/* The address space of the hash table and voxel pool when they are only read (ray casting).
 * A kernel may define them first, e.g. as `volatile __global` to keep the Intel FPGA compiler
 * from building a load cache (the paper's HashClcache / VoxelClcache = 0). */
#ifndef KF_HASH_SPACE
#define KF_HASH_SPACE KF_GLOBAL
#endif
#ifndef KF_VOXEL_SPACE
#define KF_VOXEL_SPACE KF_GLOBAL
#endif

#endif /* KF_SHARED_PLATFORM_H */
