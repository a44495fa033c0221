#pragma once
// `knobfusion serve`: the session, the producer listeners (knobfusion protocol, tablet protocol)
// and the browser viewer in one process. start() binds everything or throws; stop() stops
// accepting, lets the producers' queued frames finish, and writes the run's outputs.
#include <list>
#include <memory>
#include <mutex>
#include <thread>

#include "knobfusion/server/http_viewer.hpp"
#include "knobfusion/server/local_source.hpp"
#include "knobfusion/server/server_context.hpp"
#include "knobfusion/server/socket.hpp"

namespace kf::server {

struct BoundPorts {
  int kf = -1, tablet = -1, http = -1;
};

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Throws kf::Error for a bad configuration (non-loopback bind without token) or a port that
  // cannot be bound.
  void start();
  BoundPorts ports() const { return ports_; }
  // Idempotent. Returns the output folder.
  std::string stop();

  Session& session() { return *session_; }
  ServerContext& context() { return *ctx_; }

 private:
  using Handler = void (*)(Socket, ServerContext&);
  void accept_loop(const Socket& listener, Handler handler, const char* what);

  ServerOptions options_;
  std::unique_ptr<ViewerHub> hub_;
  std::unique_ptr<Session> session_;
  std::unique_ptr<ServerContext> ctx_;
  std::unique_ptr<HttpViewer> http_;
  std::unique_ptr<LocalSource> source_;
  Socket kf_listener_, tablet_listener_;
  std::vector<std::thread> acceptors_;
  std::mutex connections_mutex_;
  struct Connection {
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };
  std::list<Connection> connections_;  // finished ones are joined by the accept loops
  std::atomic<int> open_connections_{0};
  BoundPorts ports_;
  bool started_ = false;  // start() completed: stop() writes the outputs
  bool stopped_ = false;
};

// Refuses a non-loopback bind without a token (kf::Error saying what to do).
void check_bind_policy(const ServerOptions& options);

}  // namespace kf::server
