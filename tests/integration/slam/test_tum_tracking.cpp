// Tracking on real data: a prefix of TUM fr1/xyz (the full 798-frame ATE is a measurement in
// docs/tracking.md, not a test), and a small copy of it with damaged files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "knobfusion/io/image_io.hpp"
#include "knobfusion/io/open_dataset.hpp"
#include "slam_test_util.hpp"
#include "test_util.hpp"

namespace kf {
namespace {

namespace fs = std::filesystem;

bool have_fr1_xyz() {
  return fs::exists(fs::path(test::tum_fr1_xyz_dir()) / "depth.txt");
}

TEST(TumSlam, FirstHundredFramesOfFr1XyzAreTrackedAccurately) {
  if (!have_fr1_xyz()) GTEST_SKIP() << "no " << test::tum_fr1_xyz_dir();
  const auto sequence = open_dataset_folder(test::tum_fr1_xyz_dir());  // 320x240 by default
  const PipelineConfig config;
  const auto pipeline = test::make_cpu_pipeline(config, sequence->intrinsics());
  const RunSummary summary = test::run_quietly(*pipeline, *sequence, 100);
  EXPECT_EQ(summary.fused, 100u);
  EXPECT_EQ(summary.tracking_failures, 0u);
  const AteResult ate = compute_ate(*sequence->ground_truth(), pipeline->trajectory());
  EXPECT_GE(ate.matches.size(), 95u);
  EXPECT_LT(ate.translation_m.rmse, 0.02);
}

// The first `frames` frames of fr1/xyz copied into `dir` (depth only, and the ground truth).
std::vector<std::string> copy_fr1_xyz_prefix(const fs::path& dir, std::size_t frames) {
  const fs::path src = test::tum_fr1_xyz_dir();
  fs::create_directories(dir / "depth");
  fs::copy_file(src / "groundtruth.txt", dir / "groundtruth.txt");
  std::ifstream in(src / "depth.txt");
  std::ofstream out(dir / "depth.txt");
  std::vector<std::string> files;
  std::string line;
  while (files.size() < frames && std::getline(in, line)) {
    out << line << "\n";
    if (line.empty() || line[0] == '#') continue;
    const std::string file = line.substr(line.find(' ') + 1);
    fs::copy_file(src / file, dir / file);
    files.push_back((dir / file).string());
  }
  return files;
}

TEST(TumSlam, TruncatedAndEmptyDepthFilesAreReportedAndSkipped) {
  if (!have_fr1_xyz()) GTEST_SKIP() << "no " << test::tum_fr1_xyz_dir();
  const test::TempDir tmp;
  const std::vector<std::string> files = copy_fr1_xyz_prefix(tmp.path() / "fr1_part", 24);
  ASSERT_EQ(files.size(), 24u);
  // Frame 10: the PNG cut off half way, as by an interrupted copy.
  fs::resize_file(files[10], fs::file_size(files[10]) / 2);
  // Frame 16: a well-formed PNG without a single reading.
  write_png_gray16(files[16], Depth16Image(640, 480, 0));

  const auto sequence = open_dataset_folder((tmp.path() / "fr1_part").string());
  const auto pipeline = test::make_cpu_pipeline({}, sequence->intrinsics());
  const RunSummary summary = test::run_quietly(*pipeline, *sequence);

  ASSERT_EQ(summary.frames, 24u);
  EXPECT_EQ(summary.load_errors, 1u);
  EXPECT_NE(summary.log[10].load_error.find(fs::path(files[10]).filename().string()),
            std::string::npos)
      << summary.log[10].load_error;
  EXPECT_FALSE(summary.log[16].result.fused);
  EXPECT_NE(summary.log[16].result.skipped_reason.find("valid"), std::string::npos);
  EXPECT_EQ(summary.tracking_failures, 0u);
  EXPECT_EQ(summary.fused, 22u);
  for (std::size_t i = 17; i < 24; ++i) EXPECT_TRUE(summary.log[i].result.fused) << i;
  EXPECT_TRUE(test::all_poses_valid(pipeline->trajectory()));
  const AteResult ate = compute_ate(*sequence->ground_truth(), pipeline->trajectory());
  EXPECT_LT(ate.translation_m.rmse, 0.02);
}

}  // namespace
}  // namespace kf
