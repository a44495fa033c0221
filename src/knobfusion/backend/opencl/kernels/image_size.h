/* Included by the kernels that have the hardcode_size knob (Depth Fusion, Combined, Ray
 * Casting); the host passes KF_HARDCODE_SIZE with their other knobs. */
#ifndef KF_IMAGE_SIZE_H
#define KF_IMAGE_SIZE_H

/* HardcodeSize: the image size as compile-time constants (the host passes KF_WIDTH and
 * KF_HEIGHT); otherwise the intrinsics argument's. */
#if KF_HARDCODE_SIZE
#define KF_IMAGE_SIZE(K)    \
  do {                      \
    (K).width = KF_WIDTH;   \
    (K).height = KF_HEIGHT; \
  } while (0)
#else
#define KF_IMAGE_SIZE(K) \
  do {                   \
  } while (0)
#endif

#endif /* KF_IMAGE_SIZE_H */
