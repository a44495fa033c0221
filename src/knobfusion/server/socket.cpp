#include "knobfusion/server/socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "knobfusion/core/error.hpp"

namespace kf::server {
namespace {

using Clock = std::chrono::steady_clock;

sockaddr_in resolve_ipv4(const std::string& host, std::uint16_t port) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* found = nullptr;
  const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || found == nullptr)
    throw Error(fmt::format("{}: cannot resolve host ({})", host, gai_strerror(rc)));
  sockaddr_in addr = *reinterpret_cast<sockaddr_in*>(found->ai_addr);
  freeaddrinfo(found);
  addr.sin_port = htons(port);
  return addr;
}

std::string errno_text() {
  return std::strerror(errno);
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

Socket& Socket::operator=(Socket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.release();
  }
  return *this;
}
int Socket::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}
void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}
void Socket::shutdown_both() const {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

Parsed<Endpoint> parse_endpoint(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return Parsed<Endpoint>::failure(fmt::format("'{}': expected HOST:PORT", text));
  const std::string port_text = text.substr(colon + 1);
  if (port_text.size() > 5 || port_text.find_first_not_of("0123456789") != std::string::npos)
    return Parsed<Endpoint>::failure(fmt::format("'{}': port must be a number", text));
  const int port = std::stoi(port_text);
  if (port < 1 || port > 65535)
    return Parsed<Endpoint>::failure(fmt::format("'{}': port must be 1..65535", text));
  return Endpoint{text.substr(0, colon), static_cast<std::uint16_t>(port)};
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

Socket listen_tcp(const std::string& host, std::uint16_t port, int backlog) {
  const sockaddr_in addr = resolve_ipv4(host, port);
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) throw Error(fmt::format("socket: {}", errno_text()));
  const int one = 1;
  setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw Error(fmt::format("{}:{}: cannot bind ({})", host, port, errno_text()));
  if (::listen(s.fd(), backlog) != 0)
    throw Error(fmt::format("{}:{}: cannot listen ({})", host, port, errno_text()));
  return s;
}

Socket bind_udp(const std::string& host, std::uint16_t port) {
  const sockaddr_in addr = resolve_ipv4(host, port);
  Socket s(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) throw Error(fmt::format("socket: {}", errno_text()));
  const int buffer = 4 << 20;  // room for a few whole images between reads
  setsockopt(s.fd(), SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
  if (::bind(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw Error(fmt::format("udp {}:{}: cannot bind ({})", host, port, errno_text()));
  return s;
}

Socket connect_tcp(const std::string& host, std::uint16_t port, double timeout_s) {
  const sockaddr_in addr = resolve_ipv4(host, port);
  const Clock::time_point start = Clock::now();
  while (true) {
    Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
    if (::connect(s.fd(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0) {
      const int one = 1;
      setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      return s;
    }
    if (seconds_since(start) > timeout_s)
      throw Error(fmt::format("{}:{}: cannot connect ({})", host, port, errno_text()));
    ::usleep(50'000);  // the server may still be starting
  }
}

std::uint16_t local_port(const Socket& socket) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  getsockname(socket.fd(), reinterpret_cast<sockaddr*>(&addr), &len);
  return ntohs(addr.sin_port);
}

std::string peer_ip(const Socket& socket) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (getpeername(socket.fd(), reinterpret_cast<sockaddr*>(&addr), &len) != 0) return "?";
  char ip[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &addr.sin_addr, ip, sizeof ip);
  return ip;
}

std::string peer_address(const Socket& socket) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (getpeername(socket.fd(), reinterpret_cast<sockaddr*>(&addr), &len) != 0) return "?";
  return fmt::format("{}:{}", peer_ip(socket), ntohs(addr.sin_port));
}

std::string set_send_buffer(const Socket& s, int bytes) {
  if (setsockopt(s.fd(), SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes) == 0) return "";
  return errno_text();
}

Socket accept_with_timeout(const Socket& listener, int timeout_ms) {
  pollfd p{listener.fd(), POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return Socket();
  Socket s(::accept4(listener.fd(), nullptr, nullptr, SOCK_CLOEXEC));
  if (s.valid()) {
    const int one = 1;
    setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  return s;
}

const char* to_string(IoStatus status) {
  switch (status) {
    case IoStatus::kOk:
      return "ok";
    case IoStatus::kClosed:
      return "connection closed";
    case IoStatus::kTruncated:
      return "connection closed in the middle of a message";
    case IoStatus::kTimeout:
      return "timed out";
    case IoStatus::kStopped:
      return "server stopping";
    case IoStatus::kError:
      return "socket error";
  }
  return "?";
}

IoStatus read_exact(const Socket& s, std::uint8_t* out, std::size_t n,
                    const std::atomic<bool>& stop, double idle_timeout_s) {
  std::size_t done = 0;
  Clock::time_point last_progress = Clock::now();
  while (done < n) {
    if (stop.load()) return IoStatus::kStopped;
    pollfd p{s.fd(), POLLIN, 0};
    const int ready = ::poll(&p, 1, 100);
    if (ready < 0 && errno != EINTR) return IoStatus::kError;
    if (ready <= 0) {
      if (idle_timeout_s > 0 && seconds_since(last_progress) > idle_timeout_s)
        return IoStatus::kTimeout;
      continue;
    }
    const ssize_t got = ::recv(s.fd(), out + done, n - done, 0);
    if (got == 0) return done == 0 ? IoStatus::kClosed : IoStatus::kTruncated;
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return done == 0 ? IoStatus::kClosed : IoStatus::kTruncated;  // reset by peer
    }
    done += static_cast<std::size_t>(got);
    last_progress = Clock::now();
  }
  return IoStatus::kOk;
}

IoStatus write_all(const Socket& s, ByteSpan data, double timeout_s,
                   const std::atomic<bool>* stop) {
  std::size_t done = 0;
  Clock::time_point last_progress = Clock::now();
  while (done < data.size()) {
    if (stop != nullptr && stop->load()) return IoStatus::kStopped;
    pollfd p{s.fd(), POLLOUT, 0};
    const int ready = ::poll(&p, 1, 100);
    if (ready < 0 && errno != EINTR) return IoStatus::kError;
    if (ready <= 0) {
      if (seconds_since(last_progress) > timeout_s) return IoStatus::kTimeout;
      continue;
    }
    const ssize_t sent = ::send(s.fd(), data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (sent < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return IoStatus::kClosed;
    }
    done += static_cast<std::size_t>(sent);
    last_progress = Clock::now();
  }
  return IoStatus::kOk;
}

bool send_datagram(const Socket& udp, const std::string& ip, std::uint16_t port, ByteSpan data) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, ip.c_str(), &addr.sin_addr) != 1) return false;
  return ::sendto(udp.fd(), data.data(), data.size(), MSG_NOSIGNAL,
                  reinterpret_cast<const sockaddr*>(&addr),
                  sizeof addr) == static_cast<ssize_t>(data.size());
}

Bytes receive_datagram(const Socket& udp, int timeout_ms) {
  pollfd p{udp.fd(), POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return {};
  Bytes buffer(65536);
  const ssize_t got = ::recv(udp.fd(), buffer.data(), buffer.size(), 0);
  if (got <= 0) return {};
  buffer.resize(static_cast<std::size_t>(got));
  return buffer;
}

}  // namespace kf::server
