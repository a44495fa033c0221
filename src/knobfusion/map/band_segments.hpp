#pragma once
// The allocation pass's per-pixel geometry: the truncation band [d - mu, d + mu] of a pixel's
// ray as a segment in block units (world frame), whose blocks BlockAllocator allocates. Defined
// once in scalar code (band_segment), and for a whole image row in Highway lanes on the active
// SIMD target (core/simd_target.hpp), each lane doing the scalar's float operations in the same
// order, so that the segments have the same bits on every target.
#include <cstdint>
#include <vector>

namespace kf {

// The camera pose and band of one frame, as the lanes read them.
struct BandGeometry {
  float R_W_C[9];  // row-major
  float t_W_C[3];  // metres
  float mu_m;
  float inv_block_m;  // 1 / the block's side in metres
};

// The ends a = p_C - band and b = p_C + band, band = mu p_C / |p_C|, of the band of camera point
// p_C (metres), in block units of the world frame: (R_W_C x + t_W_C) / block.
void band_segment(const BandGeometry& g, const float p_C[3], float a[3], float b[3]);

// The band segments of one image row, one per pixel with a reading (depth > 0), in pixel order:
// the ends, floor(a) as a block, and whether floor(b) is the same block (then that block is the
// segment's only one). Arrays are structure-of-arrays with room for a vector of slack.
struct BandRow {
  static constexpr int kSlack = 64;  // floats: a whole vector of any target past the last one
  std::vector<float> a[3], b[3];
  std::vector<std::int32_t> cell[3], single;  // single: 0 or -1
  int count = 0;
};

// ray_x[x] = (x - cx) / fx, ray_y = (y - cy) / fy: p_C = (ray_x d, ray_y d, d).
void band_segments_row(const BandGeometry& g, const float* ray_x, float ray_y,
                       const float* depth_row_m, int width, BandRow& out);

}  // namespace kf
