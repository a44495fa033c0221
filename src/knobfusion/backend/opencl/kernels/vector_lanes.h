/* OpenCL vector types of KF_VW lanes (8 or 16) for the kernels' explicitly vectorised forms
 * (voxel_vector, pixel_vector): the types, loads and conversions by width, and gathers written
 * lane by lane (OpenCL C has no gather; LLVM turns these into vgather on AVX-512). The
 * including file defines KF_VW. */
#ifndef KF_VECTOR_LANES_H
#define KF_VECTOR_LANES_H

#define KF_VTYPE_(t, n) t##n
#define KF_VTYPE(t, n) KF_VTYPE_(t, n)
typedef KF_VTYPE(float, KF_VW) kf_vfloat;
typedef KF_VTYPE(int, KF_VW) kf_vint;
typedef KF_VTYPE(uint, KF_VW) kf_vuint;
#define KF_VLOAD KF_VTYPE(vload, KF_VW)
#define KF_VSTORE KF_VTYPE(vstore, KF_VW)
#define KF_VCONVERT_FLOAT KF_VTYPE(convert_float, KF_VW)
#define KF_VCONVERT_INT KF_VTYPE(convert_int, KF_VW)
#define KF_VAS_INT KF_VTYPE(as_int, KF_VW)
#define KF_VAS_UINT KF_VTYPE(as_uint, KF_VW)

/* out = (T)(base[index.s0] FIELD, base[index.s1] FIELD, ...) as vector type VT of element type
 * T, FIELD empty or e.g. `.x`. */
#if KF_VW == 16
#define KF_VLANES ((kf_vint)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#define KF_VGATHER_T(out, VT, T, base, index, FIELD)                            \
  do {                                                                          \
    (out) = (VT)((T)((base)[(index).s0] FIELD), (T)((base)[(index).s1] FIELD),  \
                 (T)((base)[(index).s2] FIELD), (T)((base)[(index).s3] FIELD),  \
                 (T)((base)[(index).s4] FIELD), (T)((base)[(index).s5] FIELD),  \
                 (T)((base)[(index).s6] FIELD), (T)((base)[(index).s7] FIELD),  \
                 (T)((base)[(index).s8] FIELD), (T)((base)[(index).s9] FIELD),  \
                 (T)((base)[(index).sa] FIELD), (T)((base)[(index).sb] FIELD),  \
                 (T)((base)[(index).sc] FIELD), (T)((base)[(index).sd] FIELD),  \
                 (T)((base)[(index).se] FIELD), (T)((base)[(index).sf] FIELD)); \
  } while (0)
#elif KF_VW == 8
#define KF_VLANES ((kf_vint)(0, 1, 2, 3, 4, 5, 6, 7))
#define KF_VGATHER_T(out, VT, T, base, index, FIELD)                            \
  do {                                                                          \
    (out) = (VT)((T)((base)[(index).s0] FIELD), (T)((base)[(index).s1] FIELD),  \
                 (T)((base)[(index).s2] FIELD), (T)((base)[(index).s3] FIELD),  \
                 (T)((base)[(index).s4] FIELD), (T)((base)[(index).s5] FIELD),  \
                 (T)((base)[(index).s6] FIELD), (T)((base)[(index).s7] FIELD)); \
  } while (0)
#else
#error "vector forms take 8 or 16 lanes"
#endif
#define KF_VGATHER_FIELD(out, base, index, FIELD) \
  KF_VGATHER_T(out, kf_vfloat, float, base, index, FIELD)
#define KF_VGATHER(out, base, index) KF_VGATHER_FIELD(out, base, index, )
#define KF_VGATHER_INT(out, base, index, FIELD) KF_VGATHER_T(out, kf_vint, int, base, index, FIELD)

/* Three lane vectors as one point, and kf_pose_apply / kf_dot3 lane by lane (the same
 * operations in the same order: ((m0 x + m1 y) + m2 z) + m3 per row). */
typedef struct {
  kf_vfloat x, y, z;
} kf_vfloat3;

KF_FN kf_vfloat3 kf_v3(kf_vfloat x, kf_vfloat y, kf_vfloat z) {
  kf_vfloat3 out;
  out.x = x;
  out.y = y;
  out.z = z;
  return out;
}

KF_FN kf_vfloat3 kf_vpose_apply(kf_pose T, kf_vfloat3 p) {
  return kf_v3(T.m[0] * p.x + T.m[1] * p.y + T.m[2] * p.z + T.m[3],
               T.m[4] * p.x + T.m[5] * p.y + T.m[6] * p.z + T.m[7],
               T.m[8] * p.x + T.m[9] * p.y + T.m[10] * p.z + T.m[11]);
}

KF_FN kf_vfloat kf_vdot3(kf_vfloat3 a, kf_vfloat3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

#endif /* KF_VECTOR_LANES_H */
