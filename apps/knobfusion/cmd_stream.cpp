// `knobfusion stream DATASET --to HOST:PORT`: replays a sequence to `knobfusion serve` (or any
// server of either protocol) and records every frame's round-trip latency.
#include <fmt/format.h>

#include <memory>

#include "camera_flags.hpp"
#include "commands.hpp"
#include "knobfusion/camera/openni2_source.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/io/tum_recorder.hpp"
#include "knobfusion/pipeline/open_input.hpp"
#include "knobfusion/server/replay_client.hpp"

namespace kf::cli {

namespace {

struct StreamCommand {
  std::string input = kDefaultInput;
  std::string to;
  std::string protocol = "kf";
  std::string rate = "real";
  std::string depth_format = "f32";
  float depth_scale_m = 1.0f / 5000;
  bool compress = false;
  bool color = false;
  bool no_image = false;
  bool image_compress = false;
  bool full_resolution = false;
  bool quiet = false;
  std::string latency_csv;
  std::string record_dir;
  DatasetOptions dataset;
  server::ReplayOptions replay;
};

void execute(StreamCommand& cmd) {
  server::ReplayOptions& r = cmd.replay;
  server::Parsed<server::Endpoint> to = server::parse_endpoint(cmd.to);
  if (!to) throw Error("--to " + to.error());
  r.to = to.value();
  r.protocol =
      cmd.protocol == "tablet" ? server::StreamProtocol::kTablet : server::StreamProtocol::kKf;
  r.real_rate = cmd.rate == "real";
  r.encoding.depth = cmd.depth_format == "u16" ? server::kfp::DepthFormat::kUint16
                                               : server::kfp::DepthFormat::kFloat32;
  r.encoding.depth_scale_m = cmd.depth_scale_m;
  r.encoding.depth_compression =
      cmd.compress ? server::kfp::Compression::kZlib : server::kfp::Compression::kNone;
  r.encoding.color = cmd.color;
  r.encoding.color_compression = r.encoding.depth_compression;
  r.want_image = !cmd.no_image;
  r.image_compression =
      cmd.image_compress ? server::kfp::Compression::kZlib : server::kfp::Compression::kNone;
  r.progress = !cmd.quiet;
  if (r.save_map && r.protocol != server::StreamProtocol::kKf)
    throw Error("--save-map is a request of the kf protocol (the tablet protocol has none)");
  if (!r.depth_folder.empty() && r.protocol != server::StreamProtocol::kTablet)
    throw Error("--depth-folder is for --protocol tablet (the kf protocol sends the depth as is)");
  cmd.dataset.half_resolution = !cmd.full_resolution;
  cmd.dataset.load_color = cmd.color;

  if (is_openni2_input(cmd.input) && r.frames == 0)
    throw Error("a live camera needs --frames N with stream (how many frames to send)");
  const std::unique_ptr<Sequence> sequence = open_input(cmd.input, cmd.dataset, r.frames);
  std::optional<TumRecorder> recorder;
  if (!cmd.record_dir.empty()) {
    recorder.emplace(cmd.record_dir, sequence->intrinsics());
    r.on_loaded = [&recorder](const RgbdFrame& frame) { recorder->record(frame); };
  }
  const server::ReplaySummary summary = r.protocol == server::StreamProtocol::kTablet
                                            ? server::replay_tablet(*sequence, r)
                                            : server::replay_kf(*sequence, r);
  if (!cmd.latency_csv.empty()) server::write_latency_csv(cmd.latency_csv, summary);
  fmt::print(
      "stream: {} frames, {} answered, {} images; round trip median {:.1f} ms, p95 "
      "{:.1f} ms; {:.1f} s\n",
      summary.frames.size(), summary.results, summary.images, summary.median_ms, summary.p95_ms,
      summary.wall_s);
  if (!summary.error.empty())
    throw Error(summary.error + " (the latency CSV has what was answered)");
  if (r.save_map) {
    if (!summary.saved) throw Error("stream: the server did not answer the SAVE request");
    if (!summary.saved->ok)
      throw Error("stream: the server did not save its map: " + summary.saved->detail);
    fmt::print("stream: the server saved its map to {} ({} bytes, {} frames)\n",
               summary.saved->detail, summary.saved->file_bytes, summary.saved->frames);
  }
}

}  // namespace

void add_stream_command(CLI::App& app) {
  auto cmd = std::make_shared<StreamCommand>();
  CLI::App* sub = app.add_subcommand(
      "stream", "Replay a sequence to a knobfusion server and record round-trip latencies");
  sub->add_option("dataset", cmd->input,
                  "TUM / ICL-NUIM / 7-Scenes / depth folder, a live camera (openni2://[URI], with "
                  "--frames N) or a synthetic spec");
  sub->add_option("--to", cmd->to, "server HOST:PORT")->required();
  sub->add_option("--protocol", cmd->protocol, "kf (docs/protocol.md) or tablet (the paper's)")
      ->check(CLI::IsMember({"kf", "tablet"}))
      ->capture_default_str();
  sub->add_option("--rate", cmd->rate,
                  "real: the sequence's own frame rate; max: next frame once answered")
      ->check(CLI::IsMember({"real", "max"}))
      ->capture_default_str();
  sub->add_option("--first", cmd->replay.first, "first frame")->capture_default_str();
  sub->add_option("--frames", cmd->replay.frames, "frames to send (0 = all)")
      ->capture_default_str();
  sub->add_option("--depth-format", cmd->depth_format, "kf: f32 (lossless) or u16")
      ->check(CLI::IsMember({"f32", "u16"}))
      ->capture_default_str();
  sub->add_option("--depth-scale", cmd->depth_scale_m, "kf u16: metres per unit")
      ->capture_default_str();
  sub->add_flag("--compress", cmd->compress, "kf: zlib-compress depth and colour");
  sub->add_flag("--color", cmd->color, "kf: send colour too");
  sub->add_flag("--no-image", cmd->no_image, "kf: ask for results without the rendered view");
  sub->add_flag("--image-compress", cmd->image_compress, "kf: ask for zlib-compressed views");
  sub->add_option("--token", cmd->replay.token, "token the server requires");
  sub->add_option("--udp-port", cmd->replay.udp_port,
                  "tablet: local UDP port for the images (0: ignore them)")
      ->capture_default_str();
  sub->add_option("--depth-folder", cmd->replay.depth_folder,
                  "tablet: also write the 320x180 mm depth maps the server sees (depth folder)");
  sub->add_option("--timeout", cmd->replay.result_timeout_s, "seconds to wait for an answer")
      ->capture_default_str();
  sub->add_option("--latency-csv", cmd->latency_csv, "write one line per frame to this CSV");
  sub->add_flag("--full-resolution", cmd->full_resolution, "keep 640x480 input");
  add_camera_options(sub, cmd->dataset);
  sub->add_option("--record", cmd->record_dir,
                  "write the frames sent as a TUM-layout folder with its camera.json");
  sub->add_flag("--save-map", cmd->replay.save_map,
                "kf: ask the server to save its map after the last frame (serve --save-map)");
  sub->add_flag("--quiet,-q", cmd->quiet, "no progress bar");
  sub->callback([cmd] { execute(*cmd); });
}

}  // namespace kf::cli
