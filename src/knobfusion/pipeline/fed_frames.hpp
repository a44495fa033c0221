#pragma once
// Frames fed to a pipeline one by one (a live stream, numpy arrays from Python) as the run
// report sees its Sequence: a name, the intrinsics and a count; no files, no ground truth.
#include <string>

#include "knobfusion/core/sequence.hpp"

namespace kf {

class FedFrames : public Sequence {
 public:
  FedFrames(std::string name, PinholeIntrinsics K, std::size_t frames)
      : name_(std::move(name)), K_(K), frames_(frames) {}
  std::string name() const override { return name_; }
  std::size_t size() const override { return frames_; }
  PinholeIntrinsics intrinsics() const override { return K_; }
  RgbdFrame load(std::size_t index) const override;  // throws: fed frames are not kept
  const Trajectory* ground_truth() const override { return nullptr; }
  std::optional<Pose> ground_truth_pose(std::size_t) const override { return std::nullopt; }
  std::string intrinsics_source() const override { return "the producer's camera"; }

 private:
  std::string name_;
  PinholeIntrinsics K_;
  std::size_t frames_;
};

}  // namespace kf
