#pragma once
// The JSON report of a run: what ran (input, settings, backends), how fast (per-stage median and
// p95 ms, frames per second), how well (ATE/RPE when there is ground truth), and what went
// wrong (frames skipped, tracking failures, blocks dropped at capacity).
#include <nlohmann/json.hpp>
#include <string>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/pipeline/backend_factory.hpp"
#include "knobfusion/pipeline/pipeline.hpp"
#include "knobfusion/pipeline/sequence_runner.hpp"

namespace kf {

struct RunDescription {
  std::string input;
  std::string backend_details;  // describe_backends(): the OpenCL device, preset and knob sets
};

nlohmann::json make_run_report(const RunDescription& what, const Sequence& sequence,
                               Pipeline& pipeline, const RunSummary& summary);

// ATE and RPE of the pipeline's trajectory against the sequence's ground truth, as JSON; an
// object with "error" when they cannot be computed (too few frames, no overlap).
nlohmann::json evaluate_against_ground_truth(const Trajectory& ground_truth,
                                             const Trajectory& estimate);

// One line per frame: index, timestamp, status, ms, tracking figures, allocation figures.
void write_frame_log_csv(const std::string& path, const RunSummary& summary);

}  // namespace kf
