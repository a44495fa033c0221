// `knobfusion serve`: live dense SLAM for a depth stream over TCP (knobfusion protocol or the
// paper's tablet protocol), with a browser viewer; SIGINT/SIGTERM write the run's outputs and
// the map.
#include <fmt/format.h>
#include <pthread.h>

#include <csignal>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "camera_flags.hpp"
#include "commands.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/map/map_file.hpp"
#include "knobfusion/pipeline/run_outputs.hpp"
#include "knobfusion/server/server.hpp"
#include "map_flags.hpp"
#include "setting_flags.hpp"
#include "simd_option.hpp"

namespace kf::cli {

namespace {

struct ServeCommand {
  server::ServerOptions server;
  std::string ports_file;
  double max_payload_mb = 16;
  bool no_mesh = false;
  bool no_save_map = false;
  MapFlags map_file;
  SettingFlags settings;
  std::string simd;
};

void execute(ServeCommand& cmd) {
  apply_simd_option(cmd.simd);
  server::ServerOptions& o = cmd.server;
  o.session.config = cmd.settings.resolve();
  o.session.outputs.mesh = !cmd.no_mesh;
  o.limits.max_payload_bytes = static_cast<std::uint32_t>(cmd.max_payload_mb * (1 << 20));
  server::check_bind_policy(o);
  if (!o.record_dir.empty() && o.source.empty())
    throw Error("--record records a --source (a network producer can record with stream --record)");
  o.source_dataset.load_color = o.session.config.fuse_color || o.session.config.icp.use_color;
  prepare_output_dir(o.session.out_dir);  // a folder that cannot be made fails now, not at the end
  o.session.initial_pose = cmd.map_file.start_pose();
  o.session.load_map_path = cmd.map_file.load_map;
  if (!o.session.load_map_path.empty()) {  // refused now, not when the first producer comes
    const MapFileState saved = check_map_file(o.session.load_map_path, o.session.config.map);
    fmt::print("knobfusion serve: going on from map {} (saved after {} frames)\n",
               o.session.load_map_path, saved.frames);
  }
  if (cmd.no_save_map && !cmd.map_file.save_map.empty())
    throw Error("--no-save-map and --save-map contradict each other");
  o.session.save_map_path = cmd.no_save_map                 ? ""
                            : cmd.map_file.save_map.empty() ? o.session.out_dir + "/map.kfmap"
                                                            : cmd.map_file.save_map;

  // Signals go to this thread only (sigwait below); every server thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  server::Server srv(o);
  srv.start();
  const server::BoundPorts ports = srv.ports();
  const nlohmann::json bound = {{"kf", ports.kf}, {"tablet", ports.tablet}, {"http", ports.http}};
  if (!cmd.ports_file.empty()) std::ofstream(cmd.ports_file) << bound.dump() << '\n';
  fmt::print("knobfusion serve: kf protocol {}:{}, tablet protocol {}:{}, viewer http://{}:{}/{}\n",
             o.host, ports.kf, o.host, ports.tablet, o.host, ports.http,
             o.token.empty() ? "" : "?token=...");
  fmt::print("press Ctrl-C to stop and write the outputs to {}/\n", o.session.out_dir);
  std::fflush(stdout);
  int signal_number = 0;
  sigwait(&signals, &signal_number);
  fmt::print("knobfusion serve: {} received, finishing\n",
             signal_number == SIGINT ? "SIGINT" : "SIGTERM");
  const std::string out = srv.stop();
  fmt::print("frames processed {}, dropped (queue full) {}; outputs in {}/\n",
             srv.session().frames_processed(), srv.session().frames_dropped(), out);
}

}  // namespace

void add_serve_command(CLI::App& app) {
  auto cmd = std::make_shared<ServeCommand>();
  server::ServerOptions& o = cmd->server;
  CLI::App* sub = app.add_subcommand(
      "serve",
      "Live dense SLAM server: depth frames in over TCP (knobfusion protocol, docs/protocol.md, "
      "or the paper's tablet protocol), rendered view back, browser viewer over HTTP");
  sub->add_option("--host", o.host, "address to bind (non-loopback needs --token)")
      ->capture_default_str();
  sub->add_option("--port", o.kf_port, "knobfusion-protocol TCP port (0: any free, -1: off)")
      ->capture_default_str();
  sub->add_option("--tablet-port", o.tablet_port, "tablet-protocol TCP port (0: any, -1: off)")
      ->capture_default_str();
  sub->add_option("--http-port", o.http_port, "viewer HTTP port (0: any free, -1: off)")
      ->capture_default_str();
  sub->add_option("--tablet-image-port", o.tablet_image_port,
                  "UDP port on the tablet that receives the image (0: send none)")
      ->capture_default_str();
  sub->add_option("--token", o.token, "secret every client must present (required off loopback)");
  sub->add_option("--tablet-allow", o.tablet_allow,
                  "tablet peer IP allowed when a token is set (the tablet protocol has none)");
  sub->add_option("--out", o.session.out_dir, "output folder written on shutdown")
      ->capture_default_str();
  sub->add_option("--ports-file", cmd->ports_file, "write the bound ports as JSON to this file");
  sub->add_option("--queue", o.session.queue_capacity,
                  "frames waiting for fusion at most (older ones are dropped)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub->add_option("--max-viewers", o.max_viewers, "browser viewers at once")->capture_default_str();
  sub->add_option("--max-connections", o.max_connections, "producer-port connections at once")
      ->capture_default_str();
  sub->add_option("--client-timeout", o.client_timeout_s, "drop a producer silent this long (s)")
      ->capture_default_str();
  sub->add_option("--max-width", o.limits.max_width, "largest accepted frame width")
      ->capture_default_str();
  sub->add_option("--max-height", o.limits.max_height, "largest accepted frame height")
      ->capture_default_str();
  sub->add_option("--max-payload-mb", cmd->max_payload_mb, "largest accepted message (MiB)")
      ->check(CLI::Range(0.01, 1024.0))
      ->capture_default_str();
  sub->add_option("--source", o.source,
                  "feed the session from inside the server: a live camera (openni2:// or "
                  "openni2://URI) or a sequence (played at its own rate), until it ends or the "
                  "server stops");
  sub->add_option("--record", o.record_dir,
                  "with --source: write the frames fed as a TUM-layout folder with camera.json");
  add_camera_options(sub, o.source_dataset);
  sub->add_flag("--no-mesh", cmd->no_mesh, "skip marching cubes at shutdown");
  cmd->map_file.add_to(sub, "on shutdown and on a SAVE request (default: OUT/map.kfmap)");
  sub->add_flag("--no-save-map", cmd->no_save_map, "write no map file");
  sub->add_flag("--mesh-ascii", o.session.outputs.mesh_ascii, "write the mesh as ASCII PLY");
  add_simd_option(sub, cmd->simd);
  cmd->settings.add_to(sub);
  sub->callback([cmd] { execute(*cmd); });
}

}  // namespace kf::cli
