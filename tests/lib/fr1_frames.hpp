#pragma once
// The first frames of TUM fr1/xyz at 320x240, preprocessed as the pipeline does, with their
// ground-truth poses: real depth (noise, holes, depth edges) for the bit-for-bit checks of the
// tests and the frozen input of the stage benchmarks (bench/), loaded by one function.
#include <cstddef>
#include <cstring>
#include <vector>

#include "knobfusion/backend/raycast_types.hpp"
#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/image.hpp"
#include "knobfusion/core/pose.hpp"
#include "test_util.hpp"

namespace kf::test {

struct Fr1Frames {
  PinholeIntrinsics K;
  std::vector<DepthImage> raw_depth;  // as loaded
  std::vector<DepthImage> depth;      // preprocessed (PreprocessConfig{}: 0.4-5 m)
  std::vector<ColorImage> color;      // with_color only
  std::vector<Pose> T_W_C;            // ground truth
};

// Every `stride`-th frame with ground truth of fr1/xyz in the shared data folder, `count` of
// them at most; empty when the sequence is missing.
Fr1Frames load_fr1_frames(std::size_t count, std::size_t stride, bool with_color);

// The tests' set (16 frames, every 4th, with colour), loaded once per test binary.
inline const Fr1Frames& fr1_frames() {
  static const Fr1Frames frames = load_fr1_frames(16, 4, true);
  return frames;
}

#define KF_REQUIRE_FR1(frames) \
  if ((frames).depth.empty())  \
  GTEST_SKIP() << "TUM fr1/xyz not found at " << ::kf::test::tum_fr1_xyz_dir()

inline bool same_bits(const Float4& a, const Float4& b) {
  return std::memcmp(&a, &b, sizeof(Float4)) == 0;
}

// Number of pixels whose values differ in any bit (0 = identical maps).
inline int differing_pixels(const Image<Float4>& a, const Image<Float4>& b) {
  if (a.width() != b.width() || a.height() != b.height()) return -1;
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += !same_bits(a[i], b[i]);
  return n;
}

}  // namespace kf::test
