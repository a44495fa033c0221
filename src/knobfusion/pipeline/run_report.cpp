#include "knobfusion/pipeline/run_report.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "knobfusion/core/error.hpp"
#include "knobfusion/core/simd_target.hpp"
#include "knobfusion/eval/ate.hpp"
#include "knobfusion/eval/eval_json.hpp"
#include "knobfusion/eval/rpe.hpp"
#include "knobfusion/pipeline/config_json.hpp"

namespace kf {

nlohmann::json evaluate_against_ground_truth(const Trajectory& ground_truth,
                                             const Trajectory& estimate) {
  nlohmann::json out;
  try {
    out["ate"] = ate_json(compute_ate(ground_truth, estimate));
  } catch (const Error& e) {
    out["ate"] = {{"error", e.what()}};
  }
  try {
    const RpeOptions options;
    out["rpe"] = rpe_json(compute_rpe(ground_truth, estimate, options), options);
  } catch (const Error& e) {
    out["rpe"] = {{"error", e.what()}};
  }
  return out;
}

namespace {

nlohmann::json kernels_json(const KernelReport& report) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, stats] : report) {
    const TimingSummary t = summarize(stats.launch_ms);
    nlohmann::json k = {{"launches", t.count},
                        {"median_ms", t.median_ms},
                        {"p95_ms", t.p95_ms},
                        {"total_ms", t.total_ms}};
    if (stats.cost) {
      k["local_mem_bytes"] = stats.cost->local_mem_bytes;
      k["private_mem_bytes"] = stats.cost->private_mem_bytes;
      k["preferred_work_group_multiple"] = stats.cost->preferred_work_group_multiple;
      k["max_work_group_size"] = stats.cost->max_work_group_size;
      k["build_ms"] = stats.cost->build_ms;
      k["binary_bytes"] = stats.cost->binary_bytes;
    }
    out[name] = k;
  }
  return out;
}

}  // namespace

nlohmann::json make_run_report(const RunDescription& what, const Sequence& sequence,
                               Pipeline& pipeline, const RunSummary& summary) {
  nlohmann::json report;
  report["input"] = what.input;
  report["sequence"] = sequence.name();
  report["intrinsics"] = sequence.intrinsics().to_string();
  const PinholeIntrinsics& K = sequence.intrinsics();
  report["camera"] = {{"width", K.width},
                      {"height", K.height},
                      {"fx", K.fx},
                      {"fy", K.fy},
                      {"cx", K.cx},
                      {"cy", K.cy},
                      {"source", sequence.intrinsics_source()}};
  if (const std::optional<double> scale = sequence.depth_units_per_metre())
    report["camera"]["depth_units_per_metre"] = *scale;
  const BackendConfig& backend = pipeline.config().backend;
  report["backends"] = {{"map", backend.map},
                        {"icp", backend.icp},
                        {"combined", backend.combined},
                        {"device", backend.device},
                        {"details", what.backend_details}};
  report["simd"] = {{"target", simd_target_name(active_simd_target())},
                    {"description", active_simd_description()}};
  report["settings"] = to_json_value(pipeline.config());
  nlohmann::json kernels = kernels_json(pipeline.map_backend().kernel_report());
  const nlohmann::json icp_kernels = kernels_json(pipeline.icp_backend().kernel_report());
  for (const auto& item : icp_kernels.items()) kernels[item.key()] = item.value();
  report["kernels"] = kernels;

  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, s] : pipeline.timings().summaries())
    stages[stage] = {{"median_ms", s.median_ms},
                     {"p95_ms", s.p95_ms},
                     {"mean_ms", s.mean_ms},
                     {"count", s.count}};
  report["stages"] = stages;
  const double processed = static_cast<double>(summary.frames - summary.load_errors);
  report["speed"] = {
      {"frames", summary.frames},
      {"wall_s", summary.wall_s},
      {"fps_end_to_end", summary.wall_s > 0 ? processed / summary.wall_s : 0.0},
      {"fps_pipeline", summary.pipeline_s > 0 ? processed / summary.pipeline_s : 0.0}};

  nlohmann::json problems = nlohmann::json::array();
  for (const FrameLog& f : summary.log) {
    if (!f.load_error.empty()) {
      problems.push_back({{"frame", f.index}, {"kind", "load_error"}, {"message", f.load_error}});
    } else if (!f.result.skipped_reason.empty()) {
      problems.push_back(
          {{"frame", f.index},
           {"kind", f.result.tracking.failure.empty() ? "skipped" : "tracking_failure"},
           {"message", f.result.skipped_reason}});
    }
    if (f.result.allocation.dropped_blocks > 0)
      problems.push_back({{"frame", f.index},
                          {"kind", "dropped_blocks"},
                          {"count", f.result.allocation.dropped_blocks},
                          {"pool_full", f.result.allocation.dropped_pool_full},
                          {"excess_full", f.result.allocation.dropped_excess_full}});
  }
  report["frames"] = {{"attempted", summary.frames},
                      {"fused", summary.fused},
                      {"load_errors", summary.load_errors},
                      {"tracking_failures", summary.tracking_failures},
                      {"skipped_other", summary.skipped_other},
                      {"depth_degenerate", summary.depth_degenerate},
                      {"problems", problems}};
  const TsdfMap& map = pipeline.map_backend().map();
  report["map"] = {{"allocated_blocks", map.allocated_blocks()},
                   {"pool_blocks", map.config().num_blocks},
                   {"excess_entries_used", map.used_excess_entries()},
                   {"excess_entries", map.config().excess_size},
                   {"dropped_blocks_total", summary.dropped_blocks}};
  if (const Trajectory* gt = sequence.ground_truth(); gt != nullptr)
    report["accuracy"] = evaluate_against_ground_truth(*gt, pipeline.trajectory());
  return report;
}

void write_frame_log_csv(const std::string& path, const RunSummary& summary) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw Error(fmt::format("{}: cannot open for writing", path));
  std::fprintf(
      f.get(),
      "frame,timestamp,status,frame_ms,inlier_ratio,residual_rms_m,icp_iterations,visible_blocks,"
      "new_blocks,dropped_blocks,icp_condition,depth_degenerate,photometric_terms\n");
  for (const FrameLog& l : summary.log) {
    const FrameResult& r = l.result;
    const char* status = !l.load_error.empty()         ? "load_error"
                         : r.fused                     ? "fused"
                         : !r.tracking.failure.empty() ? "tracking_failed"
                                                       : "skipped";
    std::fprintf(f.get(), "%zu,%.6f,%s,%.3f,%.4f,%.6f,%d,%ld,%ld,%ld,%.3e,%d,%ld\n", l.index,
                 l.timestamp_s, status, l.frame_ms, r.tracking.inlier_ratio,
                 r.tracking.residual_rms_m, r.tracking.iterations,
                 static_cast<long>(r.allocation.visible_blocks),
                 static_cast<long>(r.allocation.new_blocks),
                 static_cast<long>(r.allocation.dropped_blocks), r.tracking.icp_condition,
                 r.tracking.depth_degenerate ? 1 : 0, r.tracking.photometric_terms);
  }
}

}  // namespace kf
