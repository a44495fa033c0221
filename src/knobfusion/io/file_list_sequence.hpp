#pragma once
// The Sequence behind every file-based reader (TUM, ICL-NUIM, plain folder): a list of depth
// (and optional colour) image files, fixed intrinsics, optional ground truth. The readers
// differ only in how they build the list; loading, flipping, downscaling and ground-truth
// lookup live here. load() is const and touches no shared state, so frames may be loaded from
// several threads (FramePrefetcher does).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/io/dataset_options.hpp"
#include "knobfusion/io/image_resample.hpp"

namespace kf {

struct FrameFiles {
  double timestamp_s = 0;
  std::string depth_path;
  std::string color_path;  // empty: no colour
  // The colour image's own capture time, where the sequence records one apart from the depth's.
  std::optional<double> color_timestamp_s;
};

struct FileListSequenceSpec {
  std::string name;
  std::vector<FrameFiles> frames;
  // Intrinsics of a full-size frame as load() returns it (after flip_rows; fy > 0). Every
  // depth and colour file must be exactly width x height.
  PinholeIntrinsics full_intrinsics;
  float metres_per_unit = 1.0f / 5000.0f;
  // A raw depth value that means "no reading" besides 0 (7-Scenes: 65535).
  std::uint16_t no_reading_raw = 0;
  // Where full_intrinsics came from, for the report ("preset ros-default", a camera.json path).
  std::string intrinsics_source;
  // The files' rows are stored in the opposite vertical order from full_intrinsics (ICL-NUIM).
  bool flip_rows = false;
  bool half_resolution = true;
  DepthDownscaleOptions downscale;
  bool has_ground_truth = false;
  Trajectory ground_truth;
  std::string ground_truth_path;  // for messages
  double max_ground_truth_gap_s = 0.02;
  double frame_period_s = 1.0 / 30.0;
};

class FileListSequence : public Sequence {
 public:
  // Throws InputError when there are no frames or the ground truth overlaps no frame.
  explicit FileListSequence(FileListSequenceSpec spec);

  std::string name() const override { return spec_.name; }
  std::size_t size() const override { return spec_.frames.size(); }
  PinholeIntrinsics intrinsics() const override { return intrinsics_; }
  // Throws InputError naming the file and the frame index when an image is bad.
  RgbdFrame load(std::size_t index) const override;
  const Trajectory* ground_truth() const override;
  std::optional<Pose> ground_truth_pose(std::size_t index) const override;
  double frame_period_s() const override { return spec_.frame_period_s; }
  std::string intrinsics_source() const override { return spec_.intrinsics_source; }
  // The reciprocal of the float scale, to 1e-3 units (scales are whole numbers: 5000, 1000).
  std::optional<double> depth_units_per_metre() const override {
    return std::round(1e3 / static_cast<double>(spec_.metres_per_unit)) / 1e3;
  }

  const FrameFiles& files(std::size_t index) const { return spec_.frames.at(index); }

 private:
  DepthImage load_depth(std::size_t index) const;
  ColorImage load_color(std::size_t index) const;

  FileListSequenceSpec spec_;
  PinholeIntrinsics intrinsics_;
};

// The camera of a dataset folder by the precedence of camera_file.hpp: options.camera
// (--camera), else the reader's own when options.intrinsics_preset was given, else the
// folder's camera.json, else the reader's own (spec as the reader filled it, named
// `own_source`). `stamped`: the frames have timestamps of their own (a camera's frame_rate is
// then refused); otherwise frame_rate re-times them. Throws InputError naming the file.
void choose_camera(FileListSequenceSpec& spec, const std::string& folder,
                   const DatasetOptions& options, const std::string& own_source, bool stamped);

// Median spacing of the timestamps (1/30 s when there are fewer than two).
double median_frame_period_s(const std::vector<FrameFiles>& frames);

}  // namespace kf
