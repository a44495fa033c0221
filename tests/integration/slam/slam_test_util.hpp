#pragma once
// Helpers of the end-to-end SLAM tests: a CPU pipeline with given settings, and a Sequence
// wrapper that corrupts chosen frames of another sequence.
#include <map>
#include <memory>

#include "knobfusion/core/error.hpp"
#include "knobfusion/core/sequence.hpp"
#include "knobfusion/eval/ate.hpp"
#include "knobfusion/pipeline/backend_factory.hpp"
#include "knobfusion/pipeline/pipeline.hpp"
#include "knobfusion/pipeline/sequence_runner.hpp"

namespace kf::test {

inline std::unique_ptr<Pipeline> make_cpu_pipeline(const PipelineConfig& config,
                                                   const PinholeIntrinsics& K) {
  PipelineConfig cpu = config;
  cpu.backend = BackendConfig{};
  DeviceRegistry none;  // the CPU backends open no device
  return std::make_unique<Pipeline>(cpu, K, make_map_backend(cpu, none, K.width, K.height),
                                    make_icp_backend(cpu, none, K.width, K.height));
}

inline RunSummary run_quietly(Pipeline& pipeline, const Sequence& sequence,
                              std::size_t max_frames = static_cast<std::size_t>(-1)) {
  RunOptions options;
  options.progress = false;
  options.max_frames = max_frames;
  return run_sequence(pipeline, sequence, options);
}

enum class Corruption {
  kAllZeros,      // no depth reading at all
  kAllNaN,        // every reading NaN
  kSomeNaN,       // every third reading NaN: still a usable frame
  kForeignScene,  // a flat wall 0.5 m away: valid depth that matches nothing in the map
  kLoadError,     // load() throws InputError, as a truncated file does
};

// `inner` with the frames named in `corruptions` replaced; everything else passes through.
class CorruptedSequence final : public Sequence {
 public:
  CorruptedSequence(const Sequence& inner, std::map<std::size_t, Corruption> corruptions)
      : inner_(inner), corruptions_(std::move(corruptions)) {}

  std::string name() const override { return inner_.name() + " (corrupted)"; }
  std::size_t size() const override { return inner_.size(); }
  PinholeIntrinsics intrinsics() const override { return inner_.intrinsics(); }
  const Trajectory* ground_truth() const override { return inner_.ground_truth(); }
  std::optional<Pose> ground_truth_pose(std::size_t i) const override {
    return inner_.ground_truth_pose(i);
  }

  RgbdFrame load(std::size_t index) const override {
    const auto it = corruptions_.find(index);
    if (it != corruptions_.end() && it->second == Corruption::kLoadError)
      throw InputError("frame_" + std::to_string(index) + ".png", "truncated image data");
    RgbdFrame frame = inner_.load(index);
    if (it == corruptions_.end()) return frame;
    std::size_t k = 0;
    for (float& d : frame.depth_m.pixels()) {
      switch (it->second) {
        case Corruption::kAllZeros:
          d = 0.f;
          break;
        case Corruption::kAllNaN:
          d = std::numeric_limits<float>::quiet_NaN();
          break;
        case Corruption::kSomeNaN:
          if (k % 3 == 0) d = std::numeric_limits<float>::quiet_NaN();
          break;
        case Corruption::kForeignScene:
          d = 0.5f;
          break;
        case Corruption::kLoadError:
          break;
      }
      ++k;
    }
    return frame;
  }

 private:
  const Sequence& inner_;
  std::map<std::size_t, Corruption> corruptions_;
};

// Every pose of the trajectory finite and rigid.
inline bool all_poses_valid(const Trajectory& trajectory) {
  for (const StampedPose& p : trajectory)
    if (!is_valid_pose(p.T_W_C, 1e-4)) return false;
  return true;
}

}  // namespace kf::test
