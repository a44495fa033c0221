#include <gtest/gtest.h>

#include <filesystem>

#include "io_test_fixtures.hpp"
#include "knobfusion/io/intrinsics_presets.hpp"
#include "knobfusion/io/trajectory_io.hpp"
#include "knobfusion/io/tum_sequence.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;
using test::TempDir;
using test::TumFixture;

float raw_m(int x, int y, int frame) {
  return static_cast<float>(test::pattern_depth(640, 480, frame).at(x, y)) / 5000.0f;
}

TEST(TumSequence, FullResolutionDepthIntrinsicsAndTimestamps) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  DatasetOptions options;
  options.half_resolution = false;
  const auto seq = open_tum_sequence(folder, options);
  ASSERT_EQ(seq->size(), 3u);
  EXPECT_EQ(seq->name(), "seq");
  EXPECT_EQ(seq->intrinsics(), tum_intrinsics_preset("ros-default", ""));
  EXPECT_EQ(seq->intrinsics().fx, 525.0f);
  EXPECT_NEAR(seq->frame_period_s(), 1.0 / 30, 1e-5);
  const RgbdFrame f = seq->load(2);
  EXPECT_EQ(f.index, 2u);
  EXPECT_NEAR(f.timestamp_s, 1305031102.0 + 2 / 30.0, 1e-5);
  ASSERT_EQ(f.depth_m.width(), 640);
  EXPECT_FLOAT_EQ(f.depth_m.at(7, 33), raw_m(7, 33, 2));
  EXPECT_FALSE(f.color.has_value());
  EXPECT_NE(f.source.find("depth/2.png"), std::string::npos);
}

TEST(TumSequence, HalfResolutionAveragesBlocksAndScalesIntrinsics) {
  TempDir dir;
  const auto seq = open_tum_sequence(TumFixture{}.write(dir.path() / "seq"));
  EXPECT_EQ(seq->intrinsics(), tum_intrinsics_preset("ros-default", "").downsampled(2));
  EXPECT_FLOAT_EQ(seq->intrinsics().cx, 159.5f);
  const RgbdFrame f = seq->load(1);
  ASSERT_EQ(f.depth_m.width(), 320);
  ASSERT_EQ(f.depth_m.height(), 240);
  const int x = 13, y = 101;
  const float expected = (raw_m(2 * x, 2 * y, 1) + raw_m(2 * x + 1, 2 * y, 1) +
                          raw_m(2 * x, 2 * y + 1, 1) + raw_m(2 * x + 1, 2 * y + 1, 1)) /
                         4;
  EXPECT_NEAR(f.depth_m.at(x, y), expected, 1e-6);
}

TEST(TumSequence, ColourIsAssociatedAndUnmatchedDepthDropped) {
  TempDir dir;
  TumFixture fixture;
  fixture.frames = 4;
  const std::string folder = fixture.write(dir.path() / "seq");
  // Drop colour frame 2 from rgb.txt: depth 2 has no partner within 20 ms.
  test::write_text(folder + "/rgb.txt",
                   "1305031102.010000 rgb/0.png\n1305031102.043333 rgb/1.png\n"
                   "1305031102.110000 rgb/3.png\n");
  DatasetOptions options;
  options.load_color = true;
  const auto seq = open_tum_sequence(folder, options);
  ASSERT_EQ(seq->size(), 3u);
  const RgbdFrame f = seq->load(2);  // depth frame 3
  EXPECT_NEAR(f.timestamp_s, 1305031102.0 + 3 / 30.0, 1e-5);
  // The colour keeps its own capture time (the pipeline resamples it at the depth's).
  ASSERT_TRUE(f.color_timestamp_s.has_value());
  EXPECT_NEAR(*f.color_timestamp_s, 1305031102.110000, 1e-6);
  const RgbdFrame first = seq->load(0);
  EXPECT_NEAR(first.color_timestamp_s.value_or(0) - first.timestamp_s, 0.010, 1e-5);
  ASSERT_TRUE(f.color.has_value());
  ASSERT_EQ(f.color->width(), 320);
  EXPECT_EQ(f.color->at(10, 20).b, 120);  // frame 3's blue
  EXPECT_EQ(f.color->at(10, 20).r, 21);   // mean of x = 20, 21 rounds to 21
  EXPECT_EQ(f.color->at(10, 20).g, 41);   // mean of y = 40, 41
  EXPECT_FLOAT_EQ(f.depth_m.at(0, 0),
                  (raw_m(0, 0, 3) + raw_m(1, 0, 3) + raw_m(0, 1, 3) + raw_m(1, 1, 3)) / 4);
}

TEST(TumSequence, GroundTruthIsInterpolatedAtDepthTimestamps) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  const auto seq = open_tum_sequence(folder);
  ASSERT_NE(seq->ground_truth(), nullptr);
  const Trajectory gt = read_tum_trajectory(folder + "/groundtruth.txt");
  for (std::size_t i = 0; i < seq->size(); ++i) {
    const auto pose = seq->ground_truth_pose(i);
    ASSERT_TRUE(pose.has_value());
    EXPECT_NEAR(pose->translation().x(), static_cast<double>(i) / 30, 2e-6);
    const auto direct = interpolate_pose(gt, seq->load(i).timestamp_s, 0.02);
    EXPECT_LT((pose->matrix() - direct->matrix()).norm(), 1e-12);
  }
  TumFixture no_gt;
  no_gt.with_ground_truth = false;
  const auto bare = open_tum_sequence(no_gt.write(dir.path() / "bare"));
  EXPECT_EQ(bare->ground_truth(), nullptr);
  EXPECT_FALSE(bare->ground_truth_pose(0).has_value());
}

TEST(TumSequence, MissingFolderListsAndEmptyLists) {
  TempDir dir;
  expect_input_error([&] { open_tum_sequence(dir.file("nope")); }, {"nope", "not found"});
  expect_input_error([&] { open_tum_sequence(dir.path().string()); }, {"depth.txt", "not found"});
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  DatasetOptions color;
  color.load_color = true;
  fs::remove(folder + "/rgb.txt");
  expect_input_error([&] { open_tum_sequence(folder, color); }, {"rgb.txt", "not found"});
  EXPECT_EQ(open_tum_sequence(folder)->size(), 3u);  // depth only: rgb.txt is not needed
  test::write_text(folder + "/rgb.txt", "# nothing\n");
  expect_input_error([&] { open_tum_sequence(folder, color); }, {"rgb.txt", "no entries"});
  test::write_text(folder + "/rgb.txt", "1305031110.0 rgb/0.png\n");
  expect_input_error([&] { open_tum_sequence(folder, color); }, {"rgb.txt", "no colour frame"});
  test::write_text(folder + "/depth.txt", "# header only\n");
  expect_input_error([&] { open_tum_sequence(folder); }, {"depth.txt", "no entries"});
}

TEST(TumSequence, MalformedListsNameFileAndLine) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  test::write_text(folder + "/depth.txt", "1305031102.0 depth/0.png\n1305031101.0 depth/1.png\n");
  expect_input_error([&] { open_tum_sequence(folder); }, {"depth.txt:2:", "not increasing"});
  test::write_text(folder + "/depth.txt", "1305031102.0 depth/0.png\ninf depth/1.png\n");
  expect_input_error([&] { open_tum_sequence(folder); }, {"depth.txt:2:", "not finite"});
  test::write_text(folder + "/depth.txt", "1305031102.0 depth/0.png\n");
  test::write_text(folder + "/groundtruth.txt", "1305031102.0 0 0 nan 0 0 0 1\n");
  expect_input_error([&] { open_tum_sequence(folder); }, {"groundtruth.txt:1:", "tz"});
}

TEST(TumSequence, GroundTruthOverlappingNoFrameIsAnError) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  test::write_text(folder + "/groundtruth.txt",
                   "1305039999.0 0 0 0 0 0 0 1\n1305040000.0 0 0 0 0 0 0 1\n");
  expect_input_error([&] { open_tum_sequence(folder); },
                     {"groundtruth.txt", "overlaps no depth frame"});
}

TEST(TumSequence, BadDepthFrameNamesFileAndFrameIndex) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  const auto seq = open_tum_sequence(folder);
  write_png_gray16(folder + "/depth/1.png", test::pattern_depth(320, 240, 1));
  expect_input_error([&] { seq->load(1); }, {"depth/1.png", "frame 1", "expected 640x480"});
  write_png_rgb8(folder + "/depth/2.png", test::pattern_color(640, 480, 2));
  expect_input_error([&] { seq->load(2); }, {"depth/2.png", "frame 2", "expected 16-bit"});
  fs::remove(folder + "/depth/0.png");
  expect_input_error([&] { seq->load(0); }, {"depth/0.png", "frame 0", "not found"});
  EXPECT_THROW(seq->load(3), Error);
}

TEST(TumSequence, IntrinsicsPresets) {
  EXPECT_EQ(auto_tum_preset_name("/data/rgbd_dataset_freiburg2_xyz"), "freiburg2");
  EXPECT_EQ(auto_tum_preset_name("/data/tum_fr1_xyz/"), "freiburg1");
  EXPECT_EQ(auto_tum_preset_name("/data/FR3_office"), "freiburg3");
  EXPECT_EQ(auto_tum_preset_name("/data/my_scan"), "ros-default");
  EXPECT_FLOAT_EQ(tum_intrinsics_preset("auto", "x/freiburg1_desk").fx, 517.3f);
  EXPECT_FLOAT_EQ(tum_intrinsics_preset("freiburg3", "").cy, 247.6f);
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "rgbd_dataset_freiburg2_desk");
  DatasetOptions options;
  options.intrinsics_preset = "auto";
  EXPECT_FLOAT_EQ(open_tum_sequence(folder, options)->intrinsics().fx, 520.9f / 2);
  DatasetOptions bad_gap;
  bad_gap.max_time_diff_s = -1;
  EXPECT_THROW(open_tum_sequence(folder, bad_gap), Error);
  options.intrinsics_preset = "freiburg9";
  try {
    open_tum_sequence(folder, options);
    FAIL() << "unknown preset accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ros-default, freiburg1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace kf
