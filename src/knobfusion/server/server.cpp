#include "knobfusion/server/server.hpp"

#include <fmt/format.h>

#include <csignal>

#include "knobfusion/core/error.hpp"
#include "knobfusion/pipeline/open_input.hpp"
#include "knobfusion/server/connections.hpp"
#include "knobfusion/server/log.hpp"

namespace kf::server {

void check_bind_policy(const ServerOptions& options) {
  if (!is_loopback_host(options.host) && options.token.empty())
    throw Error(fmt::format(
        "serve: binding to {} exposes the server beyond this machine; give --token SECRET (clients "
        "must present it) or bind to 127.0.0.1",
        options.host));
  if (options.token.size() > kfp::kMaxTokenBytes)
    throw Error(fmt::format("serve: --token is longer than {} bytes", kfp::kMaxTokenBytes));
}

Server::Server(ServerOptions options) : options_(std::move(options)) {
  hub_ = std::make_unique<ViewerHub>(options_.max_viewers);
  session_ = std::make_unique<Session>(options_.session, *hub_);
  ctx_ = std::make_unique<ServerContext>(options_, *session_, *hub_);
}

Server::~Server() {
  stop();
}

void Server::start() {
  check_bind_policy(options_);
  std::signal(SIGPIPE, SIG_IGN);  // a viewer that vanishes mid-write must not kill the server
  if (options_.kf_port >= 0) {
    kf_listener_ = listen_tcp(options_.host, static_cast<std::uint16_t>(options_.kf_port));
    ports_.kf = local_port(kf_listener_);
  }
  if (options_.tablet_port >= 0) {
    tablet_listener_ = listen_tcp(options_.host, static_cast<std::uint16_t>(options_.tablet_port));
    ports_.tablet = local_port(tablet_listener_);
  }
  if (options_.http_port >= 0) {
    http_ = std::make_unique<HttpViewer>(*ctx_);
    http_->start(options_.host, options_.http_port);
    ports_.http = http_->port();
  }
  if (kf_listener_.valid())
    acceptors_.emplace_back([this] { accept_loop(kf_listener_, serve_kf_connection, "kf"); });
  if (tablet_listener_.valid())
    acceptors_.emplace_back(
        [this] { accept_loop(tablet_listener_, serve_tablet_connection, "tablet"); });
  log_event("listening on {}: kf protocol {}, tablet protocol {}, viewer http {}", options_.host,
            ports_.kf, ports_.tablet, ports_.http);
  if (!options_.source.empty())
    source_ = std::make_unique<LocalSource>(
        *ctx_, open_input(options_.source, options_.source_dataset), options_.record_dir);
  started_ = true;
}

void Server::accept_loop(const Socket& listener, Handler handler, const char* what) {
  while (!ctx_->stopping.load()) {
    Socket client = accept_with_timeout(listener, 100);
    if (!client.valid()) continue;
    const std::string peer = peer_address(client);
    if (open_connections_.load() >= options_.max_connections) {
      ctx_->client_dropped(peer,
                           fmt::format("refused: {} connections open", options_.max_connections));
      continue;
    }
    ctx_->client_accepted();
    log_event("{}: {} connection accepted", peer, what);
    ++open_connections_;
    const std::lock_guard<std::mutex> lock(connections_mutex_);
    connections_.remove_if([](Connection& c) {
      if (!c.done->load()) return false;
      c.thread.join();
      return true;
    });
    auto done = std::make_shared<std::atomic<bool>>(false);
    std::thread thread([this, handler, done, s = std::move(client)]() mutable {
      try {
        handler(std::move(s), *ctx_);
      } catch (const std::exception& e) {
        log_event("connection handler failed: {}", e.what());
      }
      --open_connections_;
      *done = true;
    });
    connections_.push_back({std::move(thread), done});
  }
}

std::string Server::stop() {
  if (stopped_) return options_.session.out_dir;
  stopped_ = true;
  log_event("stopping: finishing queued frames, then writing outputs");
  ctx_->stopping = true;
  for (std::thread& t : acceptors_) t.join();
  if (source_) source_->join();
  {
    const std::lock_guard<std::mutex> lock(connections_mutex_);
    for (Connection& c : connections_) c.thread.join();
  }
  if (http_) http_->stop();
  if (!started_) return options_.session.out_dir;  // a start that failed leaves no outputs
  const std::string out = session_->finish(ctx_->stats());
  log_event("outputs written to {}/", out);
  return out;
}

}  // namespace kf::server
