#pragma once
// Runs a pipeline over a sequence: frames prefetched on a background thread, frames that fail
// to load reported and skipped (the run continues), one log entry per frame.
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/pipeline/pipeline.hpp"

namespace kf {

struct FrameLog {
  std::size_t index = 0;
  double timestamp_s = 0;
  std::string load_error;  // non-empty: the frame could not be read
  FrameResult result;      // valid when load_error is empty
  double frame_ms = 0;     // pipeline time of this frame (excluding loading)
};

struct RunSummary {
  std::size_t frames = 0;  // frames attempted
  std::size_t fused = 0;
  std::size_t load_errors = 0;
  std::size_t tracking_failures = 0;
  std::size_t skipped_other = 0;  // invalid depth, missing ground truth
  // Tracked frames whose depth-only system was degenerate (TrackingResult::depth_degenerate).
  std::size_t depth_degenerate = 0;
  long dropped_blocks = 0;  // summed over frames
  double wall_s = 0;        // whole loop, loading included
  double pipeline_s = 0;    // sum of per-frame pipeline times
  std::vector<FrameLog> log;
};

struct RunOptions {
  std::size_t first = 0;
  std::size_t max_frames = std::numeric_limits<std::size_t>::max();
  bool progress = true;
  // Called after each frame with its log and the frame itself (null when it failed to load).
  std::function<void(const FrameLog&, const RgbdFrame*)> on_frame;
};

RunSummary run_sequence(Pipeline& pipeline, const Sequence& sequence, const RunOptions& options);

// Counts a frame's log into the summary (fused, tracking failure, skipped, load error, dropped
// blocks, pipeline time) and appends it; for callers that feed frames themselves.
void record_frame(RunSummary& summary, FrameLog log);

}  // namespace kf
