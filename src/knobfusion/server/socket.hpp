#pragma once
// Thin RAII over POSIX sockets: listening, connecting, and reads/writes that give up on a
// stop flag or a timeout instead of blocking forever (a silent client never pins a thread).
#include <atomic>
#include <cstdint>
#include <string>

#include "knobfusion/server/byte_io.hpp"
#include "knobfusion/server/parse_result.hpp"

namespace kf::server {

class Socket {
 public:
  Socket() = default;
  explicit Socket(int fd) : fd_(fd) {}
  ~Socket() { close(); }
  Socket(Socket&& other) noexcept : fd_(other.release()) {}
  Socket& operator=(Socket&& other) noexcept;
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  int fd() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void close();
  // Wakes a thread blocked on this socket (reads return end of stream).
  void shutdown_both() const;

 private:
  int fd_ = -1;
};

struct Endpoint {
  std::string host;
  std::uint16_t port = 0;
};
// "host:port" (IPv4 dotted quad, "localhost" or a name getaddrinfo resolves).
Parsed<Endpoint> parse_endpoint(const std::string& text);
// 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

// Throw kf::Error naming the address when they fail. Port 0 picks a free port.
Socket listen_tcp(const std::string& host, std::uint16_t port, int backlog = 16);
Socket bind_udp(const std::string& host, std::uint16_t port);
Socket connect_tcp(const std::string& host, std::uint16_t port, double timeout_s = 5.0);
std::uint16_t local_port(const Socket& socket);
std::string peer_address(const Socket& socket);  // "ip:port"
std::string peer_ip(const Socket& socket);

// Waits up to timeout_ms for a connection; an invalid Socket when none arrived.
Socket accept_with_timeout(const Socket& listener, int timeout_ms);
// Fixes SO_SNDBUF (no autotuning); "" or why it failed.
std::string set_send_buffer(const Socket& s, int bytes);

enum class IoStatus { kOk, kClosed, kTruncated, kTimeout, kStopped, kError };
const char* to_string(IoStatus status);

// Reads exactly n bytes. kClosed: the peer closed before the first byte; kTruncated: it closed
// after some. kTimeout when no byte arrived for idle_timeout_s (<= 0: no timeout); kStopped
// when `stop` became true. Polls every 100 ms for the stop flag.
IoStatus read_exact(const Socket& s, std::uint8_t* out, std::size_t n,
                    const std::atomic<bool>& stop, double idle_timeout_s);
// Writes everything or fails (peer gone, no progress for timeout_s, stop). Never raises SIGPIPE.
IoStatus write_all(const Socket& s, ByteSpan data, double timeout_s,
                   const std::atomic<bool>* stop = nullptr);
// One UDP datagram to ip:port; false when the kernel refused it.
bool send_datagram(const Socket& udp, const std::string& ip, std::uint16_t port, ByteSpan data);
// Waits up to timeout_ms for one datagram; an empty result on timeout.
Bytes receive_datagram(const Socket& udp, int timeout_ms);

}  // namespace kf::server
