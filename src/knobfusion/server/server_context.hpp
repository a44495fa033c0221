#pragma once
// What every connection handler shares: the options, the session, the viewer hub, the stop
// flag and the counters of clients served and dropped (with their reasons, for the report).
#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "knobfusion/io/dataset_options.hpp"
#include "knobfusion/server/kf_protocol.hpp"
#include "knobfusion/server/session.hpp"
#include "knobfusion/server/viewer_hub.hpp"

namespace kf::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int kf_port = 4530;                      // knobfusion protocol (TCP); -1 disables
  int tablet_port = 4532;                  // the paper's tablet protocol (TCP); -1 disables
  int http_port = 8080;                    // browser viewer (HTTP); -1 disables
  std::uint16_t tablet_image_port = 4531;  // UDP port on the tablet for the image, 0: none
  std::string token;                       // required of every client when non-empty
  std::vector<std::string> tablet_allow;   // peers allowed on the tablet port (it has no token)
  kfp::Limits limits;
  std::uint64_t tablet_max_bytes = 12ull * 1280 * 720;  // one Tango point cloud at most
  double hello_timeout_s = 10;
  double client_timeout_s = 30;  // a producer silent this long is dropped
  double write_timeout_s = 10;   // a viewer not reading this long, or a producer's last replies
  int max_connections = 16;      // producer-port connections at once (including refused ones)
  int max_viewers = 32;
  // SO_SNDBUF of a producer's connection; 0 leaves the kernel's autotuning, which may buffer
  // megabytes of replies that a slow reader then gets late instead of dropped in the outbox.
  int reply_send_buffer_bytes = 0;
  SessionOptions session;
  std::string source;  // serve --source: a camera or sequence fed inside the process
  DatasetOptions source_dataset;
  std::string record_dir;  // with source: record what it feeds
};

class ServerContext {
 public:
  ServerContext(const ServerOptions& server_options, Session& the_session, ViewerHub& the_hub)
      : options(server_options), session(the_session), hub(the_hub) {}

  const ServerOptions& options;
  Session& session;
  ViewerHub& hub;
  std::atomic<bool> stopping{false};

  // True when `presented` equals the configured token (or none is configured). Constant time.
  bool token_ok(const std::string& presented) const;
  // Logs "<peer>: dropped: <reason>" and keeps the reason for the report.
  void client_dropped(const std::string& peer, const std::string& reason);
  void client_accepted() { ++accepted_; }
  // Results a producer did not read in time (dropped from its outbox, never sent).
  void results_dropped(std::size_t n) { results_dropped_ += n; }
  nlohmann::json stats() const;

 private:
  std::atomic<std::uint64_t> accepted_{0}, dropped_{0}, results_dropped_{0};
  mutable std::mutex mutex_;
  std::deque<std::string> recent_drops_;
};

}  // namespace kf::server
