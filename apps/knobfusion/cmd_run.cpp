// `knobfusion run [DATASET] --out DIR`: dense SLAM over a recorded or synthetic sequence.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "camera_flags.hpp"
#include "commands.hpp"
#include "knobfusion/camera/openni2_source.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/io/depth_preview.hpp"
#include "knobfusion/io/tum_recorder.hpp"
#include "knobfusion/pipeline/backend_factory.hpp"
#include "knobfusion/pipeline/open_input.hpp"
#include "knobfusion/pipeline/run_outputs.hpp"
#include "knobfusion/pipeline/run_report.hpp"
#include "map_flags.hpp"
#include "setting_flags.hpp"
#include "simd_option.hpp"

namespace kf::cli {

namespace {

struct RunCommand {
  std::string input = kDefaultInput;
  std::string out = "out/run";
  std::size_t first = 0;
  std::size_t frames = 0;  // 0 = all
  DatasetOptions dataset;
  bool full_resolution = false;
  OutputOptions outputs;
  bool no_mesh = false;
  bool quiet = false;
  int previews = 3;
  SettingFlags settings;
  std::string simd;
  MapFlags map_file;
  std::string record_dir;
};

void write_previews(const RunCommand& cmd, const FrameLog& log, const RgbdFrame* frame,
                    std::size_t total, std::size_t first) {
  if (cmd.previews <= 0 || frame == nullptr) return;
  // Evenly spaced frames, first and last included.
  const std::size_t span = std::max<std::size_t>(total - 1, 1);
  for (int k = 0; k < cmd.previews; ++k) {
    const std::size_t want = first + (cmd.previews == 1 ? 0 : span * k / (cmd.previews - 1));
    if (want != log.index) continue;
    const auto dir = std::filesystem::path(cmd.out) / "depth_previews";
    std::filesystem::create_directories(dir);
    write_depth_preview((dir / fmt::format("frame_{:06d}.png", log.index)).string(),
                        frame->depth_m);
  }
}

void execute(RunCommand& cmd) {
  apply_simd_option(cmd.simd);
  const PipelineConfig config = cmd.settings.resolve();
  cmd.dataset.half_resolution = !cmd.full_resolution;
  cmd.dataset.load_color = config.fuse_color || config.icp.use_color;
  cmd.outputs.mesh = !cmd.no_mesh;

  if (is_openni2_input(cmd.input) && cmd.frames == 0)
    throw Error("a live camera needs --frames N with run (how many frames to map)");
  const std::unique_ptr<Sequence> sequence = open_input(cmd.input, cmd.dataset, cmd.frames);
  const PinholeIntrinsics K = sequence->intrinsics();
  std::optional<TumRecorder> recorder;
  if (!cmd.record_dir.empty()) recorder.emplace(cmd.record_dir, K);
  prepare_output_dir(cmd.out);
  DeviceRegistry devices;
  Pipeline pipeline(config, K, make_map_backend(config, devices, K.width, K.height),
                    make_icp_backend(config, devices, K.width, K.height));
  const std::optional<Pose> start_pose = cmd.map_file.start_pose();
  if (!cmd.map_file.load_map.empty()) {
    const MapFileState loaded = pipeline.load_map(cmd.map_file.load_map, start_pose);
    if (!cmd.quiet)
      fmt::print(stderr, "knobfusion: map {} loaded ({} blocks, saved after {} frames)\n",
                 cmd.map_file.load_map, pipeline.map_backend().map().allocated_blocks(),
                 loaded.frames);
  }

  RunOptions run;
  run.first = cmd.first;
  run.max_frames = cmd.frames == 0 ? std::numeric_limits<std::size_t>::max() : cmd.frames;
  run.progress = !cmd.quiet;
  const std::size_t total =
      std::min(run.max_frames, sequence->size() - std::min(cmd.first, sequence->size()));
  run.on_frame = [&](const FrameLog& log, const RgbdFrame* frame) {
    if (recorder && frame != nullptr) recorder->record(*frame);
    write_previews(cmd, log, frame, total, cmd.first);
  };
  if (!cmd.quiet)
    fmt::print(stderr, "knobfusion: {} frames of {} at {}x{}, {} backend\n", total,
               sequence->name(), K.width, K.height, config.backend.map);
  const RunSummary summary = run_sequence(pipeline, *sequence, run);

  if (!cmd.map_file.save_map.empty()) pipeline.save_map(cmd.map_file.save_map);
  RunDescription what{cmd.input, describe_backends(config, devices)};
  const nlohmann::json report = make_run_report(what, *sequence, pipeline, summary);
  write_run_outputs(cmd.out, pipeline, sequence->ground_truth(), report, &summary, cmd.outputs);

  fmt::print("frames {} fused {} (load errors {}, tracking failures {}), {:.1f} fps end to end\n",
             summary.frames, summary.fused, summary.load_errors, summary.tracking_failures,
             report["speed"]["fps_end_to_end"].get<double>());
  if (report.contains("accuracy") && report["accuracy"]["ate"].contains("translation"))
    fmt::print("ATE RMSE {:.4f} m\n",
               report["accuracy"]["ate"]["translation"]["rmse_m"].get<double>());
  fmt::print("outputs in {}/\n", cmd.out);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto cmd = std::make_shared<RunCommand>();
  CLI::App* sub = app.add_subcommand("run",
                                     "Dense SLAM over a sequence: track, fuse, ray cast; writes "
                                     "trajectory, mesh, render and report");
  sub->add_option("dataset", cmd->input,
                  "TUM RGB-D / ICL-NUIM / 7-Scenes / depth folder, a live camera "
                  "(openni2:// or openni2://URI, with --frames N), or a synthetic spec such as "
                  "'synthetic:trajectory=orbit,frames=120,noise=none' (default: the built-in "
                  "synthetic sequence)");
  sub->add_option("--out", cmd->out, "output folder")->capture_default_str();
  sub->add_option("--first", cmd->first, "index of the first frame to process")
      ->capture_default_str();
  sub->add_option("--frames", cmd->frames, "number of frames to process (0 = all)")
      ->capture_default_str();
  sub->add_flag("--full-resolution", cmd->full_resolution,
                "keep 640x480 input (default: halve to 320x240 as the paper)");
  add_camera_options(sub, cmd->dataset);
  sub->add_flag("--no-mesh", cmd->no_mesh, "skip marching cubes at the end");
  sub->add_flag("--mesh-ascii", cmd->outputs.mesh_ascii, "write the mesh as ASCII PLY");
  sub->add_option("--previews", cmd->previews,
                  "number of depth previews written to DIR/depth_previews")
      ->capture_default_str();
  sub->add_flag("--quiet,-q", cmd->quiet, "no progress bar");
  cmd->map_file.add_to(sub, "at the end");
  sub->add_option("--record", cmd->record_dir,
                  "write the frames fused as a TUM-layout folder with its camera.json (a live "
                  "camera's session, replayed with `run DIR --full-resolution`)");
  add_simd_option(sub, cmd->simd);
  cmd->settings.add_to(sub);
  sub->callback([cmd] { execute(*cmd); });
}

}  // namespace kf::cli
