#include "knobfusion/pipeline/sequence_runner.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "knobfusion/io/frame_prefetcher.hpp"
#include "knobfusion/pipeline/progress.hpp"

namespace kf {

RunSummary run_sequence(Pipeline& pipeline, const Sequence& sequence, const RunOptions& options) {
  RunSummary summary;
  const std::size_t first = std::min(options.first, sequence.size());
  const std::size_t end = first + std::min(options.max_frames, sequence.size() - first);
  ProgressBar progress(end - first, options.progress);
  FramePrefetcher prefetcher(sequence, 4, first, end, /*skip_errors=*/true);
  Stopwatch wall;
  while (std::optional<PrefetchedFrame> item = prefetcher.next_result()) {
    FrameLog log;
    log.index = item->index;
    if (!item->frame) {
      log.load_error = item->error;
      fmt::print(stderr, "\nknobfusion: frame {} skipped: {}\n", item->index, item->error);
    } else {
      log.timestamp_s = item->frame->timestamp_s;
      Stopwatch frame_clock;
      log.result = pipeline.process(*item->frame, sequence.ground_truth_pose(item->index));
      log.frame_ms = frame_clock.elapsed_ms();
      const FrameResult& r = log.result;
      if (!r.skipped_reason.empty())
        fmt::print(stderr, "\nknobfusion: frame {}: {}\n", item->index, r.skipped_reason);
      if (r.allocation.dropped_blocks > 0)
        fmt::print(stderr,
                   "\nknobfusion: frame {}: {} blocks not allocated (pool full: {}, excess list "
                   "full: {})\n",
                   item->index, r.allocation.dropped_blocks, r.allocation.dropped_pool_full,
                   r.allocation.dropped_excess_full);
    }
    if (options.on_frame) options.on_frame(log, item->frame ? &*item->frame : nullptr);
    record_frame(summary, std::move(log));
    progress.update(summary.frames);
  }
  progress.finish();
  summary.wall_s = wall.elapsed_ms() / 1000.0;
  return summary;
}

void record_frame(RunSummary& summary, FrameLog log) {
  ++summary.frames;
  if (!log.load_error.empty()) {
    ++summary.load_errors;
  } else {
    summary.pipeline_s += log.frame_ms / 1000.0;
    const FrameResult& r = log.result;
    summary.dropped_blocks += r.allocation.dropped_blocks;
    summary.depth_degenerate += r.tracking.depth_degenerate ? 1 : 0;
    if (r.fused) {
      ++summary.fused;
    } else if (!r.tracking.failure.empty()) {
      ++summary.tracking_failures;
    } else {
      ++summary.skipped_other;
    }
  }
  summary.log.push_back(std::move(log));
}

}  // namespace kf
