#include "fr1_frames.hpp"

#include <filesystem>

#include "knobfusion/io/open_dataset.hpp"
#include "knobfusion/pipeline/preprocess.hpp"

namespace kf::test {

Fr1Frames load_fr1_frames(std::size_t count, std::size_t stride, bool with_color) {
  Fr1Frames out;
  if (!std::filesystem::exists(tum_fr1_xyz_dir() + "/depth.txt")) return out;
  DatasetOptions options;
  options.load_color = with_color;
  const auto seq = open_dataset_folder(tum_fr1_xyz_dir(), options);
  out.K = seq->intrinsics();
  for (std::size_t i = 0; i < seq->size() && out.depth.size() < count; i += stride) {
    const std::optional<Pose> T = seq->ground_truth_pose(i);
    if (!T) continue;
    RgbdFrame frame = seq->load(i);
    out.depth.emplace_back();
    preprocess_depth(frame.depth_m, PreprocessConfig{}, out.depth.back());
    out.raw_depth.push_back(std::move(frame.depth_m));
    if (with_color) out.color.push_back(*frame.color);
    out.T_W_C.push_back(*T);
  }
  return out;
}

}  // namespace kf::test
