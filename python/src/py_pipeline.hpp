#pragma once
// The pipeline as the Python module holds it: its backends' devices, the pipeline, and the
// log of the frames it processed (for the report).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "knobfusion/pipeline/backend_factory.hpp"
#include "knobfusion/pipeline/pipeline.hpp"
#include "knobfusion/pipeline/sequence_runner.hpp"

namespace kf::py {

class PyPipeline {
 public:
  // settings_json: a full settings object (Config.to_json()); throws kf::Error when invalid.
  PyPipeline(const std::string& settings_json, const PinholeIntrinsics& K);

  // One frame; `depth` has the intrinsics' size. Not thread-safe: one thread at a time.
  FrameResult process(const RgbdFrame& frame, const std::optional<Pose>& ground_truth_T_W_C);

  Pipeline& pipeline() { return *pipeline_; }
  const PinholeIntrinsics& intrinsics() const { return K_; }
  std::size_t frames() const { return summary_.frames; }
  // The stage times of the last processed frame (ms per stage it ran).
  const std::vector<std::pair<std::string, double>>& last_stage_ms() const { return stage_ms_; }
  // report.json's content for the frames so far.
  std::string report_json();

 private:
  PinholeIntrinsics K_;
  std::unique_ptr<DeviceRegistry> devices_;
  std::unique_ptr<Pipeline> pipeline_;
  std::string backends_;
  RunSummary summary_;  // wall_s: the pipeline time (frames are fed, not loaded)
  std::vector<std::pair<std::string, double>> stage_ms_;
};

}  // namespace kf::py
