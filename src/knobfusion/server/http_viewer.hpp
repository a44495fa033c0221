#pragma once
// The browser viewer, served over HTTP (cpp-httplib) from the server process:
//   GET /              the page (embedded web/ files, no build step)
//   GET /viewer.js, /viewer.css
//   GET /events        server-sent events: one "frame" event per frame a viewer receives
//                      (status JSON, new trajectory points, the view as a PNG data URL)
//   GET /state.json    the latest status, without the image
//   GET /render.png    the latest rendered view
// With a token configured every request must carry ?token=... (the page forwards its own).
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "knobfusion/server/server_context.hpp"

namespace httplib {
class Server;
}

namespace kf::server {

class HttpViewer {
 public:
  explicit HttpViewer(ServerContext& ctx);
  ~HttpViewer();
  HttpViewer(const HttpViewer&) = delete;
  HttpViewer& operator=(const HttpViewer&) = delete;

  // Binds host:port (0 = any free port) and serves on a background thread; throws kf::Error.
  void start(const std::string& host, int port);
  int port() const { return port_; }
  void stop();

 private:
  void add_routes();
  ServerContext& ctx_;
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  std::atomic<bool> listening_done_{false};  // listen_after_bind has returned
  int port_ = 0;
};

// The embedded files of web/ by name ("index.html", ...); empty when unknown.
const std::string& web_file(const std::string& name);

}  // namespace kf::server
