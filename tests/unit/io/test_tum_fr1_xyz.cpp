// The real TUM fr1/xyz recording from the shared data folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "knobfusion/io/file_bytes.hpp"
#include "knobfusion/io/frame_prefetcher.hpp"
#include "knobfusion/io/intrinsics_presets.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/io/png_gray16_fast.hpp"
#include "knobfusion/io/trajectory_io.hpp"
#include "test_util.hpp"

namespace kf {
namespace {

class TumFr1Xyz : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(test::tum_fr1_xyz_dir() + "/depth.txt"))
      GTEST_SKIP() << "TUM fr1/xyz not found at " << test::tum_fr1_xyz_dir()
                   << " (set KF_DATA_DIR to the shared data folder)";
  }
};

TEST_F(TumFr1Xyz, FramesIntrinsicsDepthAndGroundTruth) {
  const std::string folder = test::tum_fr1_xyz_dir();
  EXPECT_EQ(detect_dataset_format(folder), DatasetFormat::kTum);
  const auto seq = open_dataset_folder(folder);
  ASSERT_EQ(seq->size(), 798u);
  const PinholeIntrinsics k = seq->intrinsics();
  EXPECT_EQ(k, tum_intrinsics_preset("ros-default", "").downsampled(2));
  EXPECT_EQ(k.width, 320);
  EXPECT_EQ(k.height, 240);
  EXPECT_FLOAT_EQ(k.fx, 262.5f);
  EXPECT_FLOAT_EQ(k.cy, 119.5f);
  EXPECT_NEAR(seq->frame_period_s(), 1.0 / 30, 0.005);

  for (std::size_t i : {std::size_t{0}, std::size_t{400}, std::size_t{797}}) {
    const RgbdFrame f = seq->load(i);
    ASSERT_EQ(f.depth_m.width(), 320);
    ASSERT_EQ(f.depth_m.height(), 240);
    std::vector<float> valid;
    for (float d : f.depth_m.pixels())
      if (d > 0) valid.push_back(d);
    EXPECT_GT(valid.size(), f.depth_m.size() / 2) << "frame " << i;  // an office desk, 0.5-3 m
    std::sort(valid.begin(), valid.end());
    EXPECT_GT(valid.front(), 0.3f);
    EXPECT_LT(valid.back(), 10.0f);
    const float median = valid[valid.size() / 2];
    EXPECT_GT(median, 0.5f);
    EXPECT_LT(median, 3.0f);
  }

  const RgbdFrame first = seq->load(0);
  EXPECT_NEAR(first.timestamp_s, 1305031102.160407, 1e-6);
  const Trajectory gt = read_tum_trajectory(folder + "/groundtruth.txt");
  const auto expected = interpolate_pose(gt, first.timestamp_s, 0.02);
  const auto pose = seq->ground_truth_pose(0);
  ASSERT_TRUE(expected.has_value());
  ASSERT_TRUE(pose.has_value());
  EXPECT_LT((pose->matrix() - expected->matrix()).norm(), 1e-12);
  // groundtruth.txt starts at 1305031098.6659 with (1.3563, 0.6305, 1.6380): frame 0 is 3.5 s
  // later, the camera has hardly moved (fr1/xyz moves ~10 cm).
  EXPECT_NEAR(pose->translation().x(), 1.35, 0.1);
}

// Every depth PNG and every associated JPEG passes the strict readers (a few seconds).
TEST_F(TumFr1Xyz, EveryFrameLoadsThroughThePrefetcher) {
  DatasetOptions options;
  options.load_color = true;
  const auto seq = open_dataset_folder(test::tum_fr1_xyz_dir(), options);
  FramePrefetcher prefetcher(*seq, 4);
  std::size_t count = 0;
  while (auto frame = prefetcher.next()) {
    ASSERT_EQ(frame->index, count);
    ASSERT_EQ(frame->depth_m.width(), 320);
    ASSERT_EQ(frame->depth_m.height(), 240);
    ASSERT_TRUE(frame->color.has_value());
    ASSERT_EQ(frame->color->width(), 320);
    ++count;
  }
  EXPECT_EQ(count, seq->size());
  EXPECT_EQ(open_dataset_folder(test::tum_fr1_xyz_dir())->size(), 798u);
}

TEST_F(TumFr1Xyz, ColourIsJpegAndAssociated) {
  DatasetOptions options;
  options.load_color = true;
  const auto seq = open_dataset_folder(test::tum_fr1_xyz_dir(), options);
  // The benchmark's associate.py (max_difference 0.02, offset 0) pairs 792 of the 798 frames.
  EXPECT_EQ(seq->size(), 792u);
  const RgbdFrame f = seq->load(10);
  ASSERT_TRUE(f.color.has_value());
  EXPECT_EQ(f.color->width(), 320);
  EXPECT_EQ(f.color->height(), 240);
}

// The recording's depth PNGs (all Sub-filtered, 15 IDATs each) take the libdeflate path and
// decode to the very samples libpng gives.
TEST_F(TumFr1Xyz, FastDepthDecodeEqualsLibpng) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(test::tum_fr1_xyz_dir() + "/depth"))
    files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 798u);
  for (std::size_t i = 0; i < files.size(); i += 19) {
    const std::vector<unsigned char> bytes = read_file_bytes(files[i]);
    Image<std::uint16_t> fast;
    ASSERT_TRUE(decode_png_gray16_fast(bytes, fast)) << files[i];
    EXPECT_EQ(fast.pixels(), decode_png_gray16_with_libpng(files[i], bytes).pixels()) << files[i];
  }
}

}  // namespace
}  // namespace kf
