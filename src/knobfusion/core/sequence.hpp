#pragma once
// A recorded or generated RGB-D sequence. Implementations: TUM RGB-D and ICL-NUIM folders,
// plain depth folders (io/), analytic synthetic scenes (synth/).
#include <cstddef>
#include <optional>
#include <string>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/frame.hpp"
#include "knobfusion/core/pose.hpp"

namespace kf {

class Sequence {
 public:
  virtual ~Sequence() = default;

  virtual std::string name() const = 0;
  virtual std::size_t size() const = 0;
  // Intrinsics of the frames load() returns (after any downscaling).
  virtual PinholeIntrinsics intrinsics() const = 0;
  // Loads frame `index` (< size()). Throws InputError naming the file when it is unreadable.
  virtual RgbdFrame load(std::size_t index) const = 0;
  // The full ground-truth trajectory (T_W_C, own timestamps), or nullptr when there is none.
  virtual const Trajectory* ground_truth() const = 0;
  // Ground-truth pose at frame `index`'s timestamp (interpolated), or nullopt when the ground
  // truth does not cover it.
  virtual std::optional<Pose> ground_truth_pose(std::size_t index) const = 0;
  // Nominal frame period (used by replay at real rate).
  virtual double frame_period_s() const { return 1.0 / 30.0; }
  // Where intrinsics() came from (a preset, a camera file, --camera), for the report.
  virtual std::string intrinsics_source() const { return "the sequence's own"; }
  // Raw depth units per metre of the files, when the frames come from integer depth images.
  virtual std::optional<double> depth_units_per_metre() const { return std::nullopt; }
};

}  // namespace kf
