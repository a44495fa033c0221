#include "py_pipeline.hpp"

#include <nlohmann/json.hpp>

#include "knobfusion/core/error.hpp"
#include "knobfusion/pipeline/config_json.hpp"
#include "knobfusion/pipeline/fed_frames.hpp"
#include "knobfusion/pipeline/run_report.hpp"

namespace kf::py {
namespace {

PipelineConfig config_from_json(const std::string& settings_json) {
  PipelineConfig config;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(settings_json);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(std::string("settings: not valid JSON (") + e.what() + ")");
  }
  apply_json(config, j, "settings");
  validate(config);
  return config;
}

}  // namespace

PyPipeline::PyPipeline(const std::string& settings_json, const PinholeIntrinsics& K)
    : K_(K), devices_(std::make_unique<DeviceRegistry>()) {
  const PipelineConfig config = config_from_json(settings_json);
  pipeline_ =
      std::make_unique<Pipeline>(config, K, make_map_backend(config, *devices_, K.width, K.height),
                                 make_icp_backend(config, *devices_, K.width, K.height));
  backends_ = describe_backends(config, *devices_);
}

FrameResult PyPipeline::process(const RgbdFrame& frame,
                                const std::optional<Pose>& ground_truth_T_W_C) {
  std::map<std::string, std::size_t> before;
  for (const auto& [stage, samples] : pipeline_->timings().samples())
    before[stage] = samples.size();
  FrameLog log;
  log.index = frame.index;
  log.timestamp_s = frame.timestamp_s;
  Stopwatch clock;
  log.result = pipeline_->process(frame, ground_truth_T_W_C);
  log.frame_ms = clock.elapsed_ms();
  stage_ms_.clear();
  for (const auto& [stage, samples] : pipeline_->timings().samples())
    if (samples.size() > before[stage]) stage_ms_.emplace_back(stage, samples.back());
  summary_.wall_s += log.frame_ms / 1000.0;
  record_frame(summary_, log);
  return log.result;
}

std::string PyPipeline::report_json() {
  const FedFrames frames("frames fed from Python", K_, summary_.frames);
  const nlohmann::json report =
      make_run_report({"python", backends_}, frames, *pipeline_, summary_);
  return report.dump();
}

}  // namespace kf::py
