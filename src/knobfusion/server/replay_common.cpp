#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "knobfusion/core/error.hpp"
#include "knobfusion/core/timer.hpp"
#include "knobfusion/server/replay_client.hpp"

namespace kf::server {

void finish_summary(ReplaySummary& summary) {
  std::vector<double> latencies;
  for (const FrameRecord& f : summary.frames)
    if (std::isfinite(f.latency_ms)) latencies.push_back(f.latency_ms);
  const TimingSummary s = summarize(latencies);
  summary.median_ms = s.median_ms;
  summary.p95_ms = s.p95_ms;
}

void write_latency_csv(const std::string& path, const ReplaySummary& summary) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw Error(fmt::format("{}: cannot open for writing", path));
  std::fprintf(f.get(),
               "frame,sequence,timestamp_s,sent_s,latency_ms,status,image_bytes,server_ms\n");
  for (const FrameRecord& r : summary.frames)
    std::fprintf(f.get(), "%zu,%llu,%.6f,%.6f,%.3f,%s,%zu,%.3f\n", r.index,
                 static_cast<unsigned long long>(r.sequence), r.timestamp_s, r.sent_s, r.latency_ms,
                 r.status.c_str(), r.image_bytes, r.server_ms);
  if (std::ferror(f.get())) throw Error(fmt::format("{}: write error", path));
}

double replay_offset_s(const Sequence& sequence, std::size_t first, std::size_t i,
                       double first_timestamp_s, double timestamp_s) {
  const double by_timestamp = timestamp_s - first_timestamp_s;
  const double by_period = static_cast<double>(i - first) * sequence.frame_period_s();
  return std::isfinite(by_timestamp) && by_timestamp >= 0 && i > first ? by_timestamp : by_period;
}

void wait_until_due(const Stopwatch& clock, double base_ms, const Sequence& sequence,
                    std::size_t first, std::size_t i, double first_timestamp_s,
                    double timestamp_s) {
  const double due_ms =
      base_ms + 1000 * replay_offset_s(sequence, first, i, first_timestamp_s, timestamp_s);
  const double wait_ms = due_ms - clock.elapsed_ms();
  if (wait_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(wait_ms));
}

}  // namespace kf::server
