// Camera descriptions (--camera, camera.json) and their precedence over a folder's own camera;
// the 7-Scenes reader.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "io_test_fixtures.hpp"
#include "knobfusion/io/camera_file.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/io/seven_scenes_sequence.hpp"
#include "knobfusion/io/tum_sequence.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;
using test::TempDir;
using test::TumFixture;

DatasetOptions full_size() {
  DatasetOptions o;
  o.half_resolution = false;
  return o;
}

TEST(CameraFlag, ParsesFourOrFiveNumbers) {
  const CameraSpec c = parse_camera_flag("585,585.5,320,240");
  EXPECT_EQ(c.fx, 585.0f);
  EXPECT_EQ(c.fy, 585.5f);
  EXPECT_EQ(c.cx, 320.0f);
  EXPECT_EQ(c.cy, 240.0f);
  EXPECT_FALSE(c.depth_scale);
  EXPECT_EQ(c.width, 0);
  EXPECT_EQ(parse_camera_flag("1,2,3,4,1000").depth_scale.value(), 1000.0);
  for (const char* bad : {"", "1,2,3", "1,2,3,4,5,6", "1,2,x,4", "1,,3,4", "-1,2,3,4", "1,2,3,4,0",
                          "1,2,3,4,nan", "1,2,3,4 "}) {
    try {
      parse_camera_flag(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--camera"), std::string::npos) << e.what();
    }
  }
}

TEST(CameraFile, KeysAreCheckedByName) {
  TempDir dir;
  const std::string path = dir.file("camera.json");
  const auto read = [&] { read_camera_file(path); };
  test::write_text(path, R"({"fx": 500, "fy": 501, "cx": 300, "cy": 200, "depth_scale": 1000})");
  const CameraSpec c = read_camera_file(path);
  EXPECT_EQ(c.fy, 501.0f);
  EXPECT_EQ(c.depth_scale.value(), 1000.0);
  EXPECT_EQ(c.source, path);
  test::write_text(path, R"({"fx": 500, "fy": 501, "cx": 300})");
  expect_input_error(read, {"camera.json", "missing key 'cy'"});
  test::write_text(path, R"({"fx": 500, "fy": 501, "cx": 300, "cy": 2, "width": 640})");
  expect_input_error(read, {"camera.json", "both 'width' and 'height'"});
  test::write_text(path, R"({"fx": 500, "fy": 501, "cx": 300, "cy": 2, "focal": 1})");
  expect_input_error(read, {"unknown key 'focal'"});
  test::write_text(path, R"({"fx": 0, "fy": 501, "cx": 300, "cy": 2})");
  expect_input_error(read, {"'fx' must be positive"});
  expect_input_error([&] { read_camera_file(path, {"depth_scale"}); }, {"missing key"});
}

TEST(CameraPrecedence, FlagOverPresetOverCameraJsonOverTheFormatsOwn) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  EXPECT_EQ(open_tum_sequence(folder, full_size())->intrinsics().fx, 525.0f);  // ros-default
  EXPECT_EQ(open_tum_sequence(folder, full_size())->intrinsics_source(), "preset ros-default");

  test::write_text(folder + "/camera.json",
                   R"({"fx": 600, "fy": 601, "cx": 310, "cy": 230, "depth_scale": 2500})");
  const auto from_file = open_tum_sequence(folder, full_size());
  EXPECT_EQ(from_file->intrinsics(), (PinholeIntrinsics{640, 480, 600, 601, 310, 230}));
  EXPECT_EQ(from_file->intrinsics_source(), folder + "/camera.json");
  const auto raw = test::pattern_depth(640, 480, 0);
  EXPECT_FLOAT_EQ(from_file->load(0).depth_m.at(5, 5), raw.at(5, 5) / 2500.0f);

  DatasetOptions preset = full_size();
  preset.intrinsics_preset = "freiburg1";
  EXPECT_EQ(open_tum_sequence(folder, preset)->intrinsics().fx, 517.3f);

  DatasetOptions flag = full_size();
  flag.camera = parse_camera_flag("700,701,320,240");
  const auto from_flag = open_tum_sequence(folder, flag);
  EXPECT_EQ(from_flag->intrinsics().fx, 700.0f);
  EXPECT_EQ(from_flag->intrinsics_source(), "--camera 700,701,320,240");
  EXPECT_FLOAT_EQ(from_flag->load(0).depth_m.at(5, 5), raw.at(5, 5) / 5000.0f);  // TUM's scale

  flag.intrinsics_preset = "freiburg1";
  EXPECT_THROW(open_tum_sequence(folder, flag), Error);  // two cameras: which one?

  test::write_text(folder + "/camera.json",
                   R"({"fx": 600, "fy": 601, "cx": 310, "cy": 230, "frame_rate": 10})");
  expect_input_error([&] { open_tum_sequence(folder, full_size()); },
                     {"camera.json", "'frame_rate' applies to folders without timestamps"});
}

TEST(CameraPrecedence, ImagesOfAnotherSizeAreRefusedByName) {
  TempDir dir;
  const std::string folder = TumFixture{}.write(dir.path() / "seq");
  test::write_text(folder + "/camera.json",
                   R"({"fx": 300, "fy": 300, "cx": 160, "cy": 120, "width": 320, "height": 240})");
  const auto seq = open_tum_sequence(folder, full_size());
  expect_input_error([&] { seq->load(1); }, {"depth/1.png", "frame 1", "expected 320x240"});
}

// A 7-Scenes sequence folder of `frames` 8x6 frames, depth (i + 1) m with pixel (0, 0) at
// 65535, the camera moving 0.1 m along x per frame.
std::string write_seven_scenes(const fs::path& folder, int frames, bool poses = true) {
  fs::create_directories(folder);
  for (int i = 0; i < frames; ++i) {
    Depth16Image d(8, 6, static_cast<std::uint16_t>(1000 * (i + 1)));
    d.at(0, 0) = 65535;
    const std::string stem = (folder / fmt::format("frame-{:06d}", i)).string();
    write_png_gray16(stem + ".depth.png", d);
    write_png_rgb8(stem + ".color.png", test::pattern_color(8, 6, i));
    if (poses)
      test::write_text(stem + ".pose.txt",
                       fmt::format("1 0 0 {}\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", 0.1 * i));
  }
  test::write_text((folder / "camera.json").string(),
                   R"({"fx": 5.85, "fy": 5.85, "cx": 3.5, "cy": 2.5})");
  return folder.string();
}

TEST(SevenScenes, DepthInMillimetresNoReadingPosesAndColour) {
  TempDir dir;
  const std::string folder = write_seven_scenes(dir.path() / "seq-01", 3);
  EXPECT_EQ(detect_dataset_format(folder), DatasetFormat::kSevenScenes);
  DatasetOptions options = full_size();
  options.load_color = true;
  const auto seq = open_dataset_folder(folder, options);
  ASSERT_EQ(seq->size(), 3u);
  EXPECT_EQ(seq->intrinsics(), (PinholeIntrinsics{8, 6, 5.85f, 5.85f, 3.5f, 2.5f}));
  EXPECT_EQ(seq->depth_units_per_metre().value(), 1000.0);
  const RgbdFrame f = seq->load(2);
  EXPECT_FLOAT_EQ(f.depth_m.at(4, 3), 3.0f);
  EXPECT_EQ(f.depth_m.at(0, 0), 0.0f) << "65535 is no reading";
  EXPECT_DOUBLE_EQ(f.timestamp_s, 2.0 / 30);
  ASSERT_TRUE(f.color.has_value());
  EXPECT_EQ(f.color->at(3, 2).b, 80);
  ASSERT_NE(seq->ground_truth(), nullptr);
  EXPECT_NEAR(seq->ground_truth_pose(2)->translation().x(), 0.2, 1e-12);
}

TEST(SevenScenes, TheFormatsOwnCameraAndErrors) {
  TempDir dir;
  const std::string folder = write_seven_scenes(dir.path() / "seq-01", 3);
  fs::remove(folder + "/camera.json");
  const auto own = open_seven_scenes_sequence(folder, full_size());
  EXPECT_EQ(own->intrinsics(), (PinholeIntrinsics{640, 480, 585, 585, 320, 240}));
  expect_input_error([&] { own->load(0); }, {"frame-000000.depth.png", "expected 640x480"});

  test::write_text(folder + "/frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  expect_input_error([&] { open_seven_scenes_sequence(folder); },
                     {"frame-000001.pose.txt", "expected 16 numbers"});
  test::write_text(folder + "/frame-000001.pose.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expect_input_error([&] { open_seven_scenes_sequence(folder); },
                     {"frame-000001.pose.txt", "not a rigid transform"});
  fs::remove(folder + "/frame-000001.pose.txt");
  EXPECT_EQ(open_seven_scenes_sequence(folder)->size(), 3u);  // a missing pose is no pose
  fs::remove(folder + "/frame-000001.depth.png");
  expect_input_error([&] { open_seven_scenes_sequence(folder); },
                     {"frame-000001.depth.png", "missing"});
  DatasetOptions preset;
  preset.intrinsics_preset = "freiburg1";
  EXPECT_THROW(open_seven_scenes_sequence(folder, preset), Error);

  const std::string no_poses = write_seven_scenes(dir.path() / "seq-02", 2, false);
  EXPECT_EQ(open_seven_scenes_sequence(no_poses)->ground_truth(), nullptr);
}

}  // namespace
}  // namespace kf
