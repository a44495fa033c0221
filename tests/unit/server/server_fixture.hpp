#pragma once
// An in-process server on free loopback ports with a small map, and a raw client for sending
// well-formed and malformed messages.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>

#include "knobfusion/pipeline/open_input.hpp"
#include "knobfusion/server/kf_protocol.hpp"
#include "knobfusion/server/server.hpp"
#include "test_util.hpp"

namespace kf::server::test {

inline const char* kSmallSynthetic = "synthetic:frames=8,width=80,height=60,noise=none,color=0";

inline ServerOptions small_server_options(const std::string& out_dir) {
  ServerOptions o;
  o.kf_port = 0;
  o.tablet_port = 0;
  o.http_port = 0;
  o.tablet_image_port = 0;
  o.hello_timeout_s = 2;
  o.client_timeout_s = 2;
  o.write_timeout_s = 2;
  o.session.out_dir = out_dir;
  o.session.config.map.num_blocks = 0x2000;
  o.session.config.map.excess_size = 0x2000;
  o.session.outputs.mesh = false;
  return o;
}

class ServerFixture : public ::testing::Test {
 protected:
  void SetUp() override { start(small_server_options(dir_.file("out"))); }
  void start(const ServerOptions& o) {
    server_.reset();
    server_ = std::make_unique<Server>(o);
    server_->start();
  }
  std::uint16_t kf_port() const { return static_cast<std::uint16_t>(server_->ports().kf); }
  std::uint16_t tablet_port() const { return static_cast<std::uint16_t>(server_->ports().tablet); }
  int http_port() const { return server_->ports().http; }
  Socket connect_kf() { return connect_tcp("127.0.0.1", kf_port()); }
  // A dropped producer frees its slot once the server has seen it go.
  void wait_for_free_producer_slot() {
    for (int i = 0; i < 500 && !server_->session().producer().empty(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(server_->session().producer(), "");
  }
  // Waits until the server has dropped at least n clients: a client that closed before the
  // server registered it as the producer would otherwise take the slot after the wait above.
  void wait_for_dropped_clients(int n) {
    for (int i = 0; i < 500 && server_->context().stats()["clients_dropped"].get<int>() < n; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GE(server_->context().stats()["clients_dropped"].get<int>(), n);
  }

  std::unique_ptr<Sequence> small_sequence() { return open_input(kSmallSynthetic, {}); }

  kf::test::TempDir dir_;
  std::unique_ptr<Server> server_;
};

inline const std::atomic<bool> kNoStop{false};

// Reads one message (header + payload); type kError with payload when the server refused.
inline std::optional<std::pair<kfp::Header, Bytes>> read_reply(const Socket& s,
                                                               double timeout_s = 5) {
  std::uint8_t head[kfp::kHeaderSize];
  if (read_exact(s, head, kfp::kHeaderSize, kNoStop, timeout_s) != IoStatus::kOk)
    return std::nullopt;
  Parsed<kfp::Header> h = kfp::parse_header(ByteSpan(head, kfp::kHeaderSize), 1u << 30);
  if (!h) return std::nullopt;
  Bytes payload(h->payload_size);
  if (read_exact(s, payload.data(), payload.size(), kNoStop, timeout_s) != IoStatus::kOk)
    return std::nullopt;
  return std::make_pair(h.value(), payload);
}

// The error code the server sent before closing, or -1 when it sent none.
inline int error_code_of(const Socket& s) {
  while (auto reply = read_reply(s)) {
    if (reply->first.type == kfp::MessageType::kError) {
      Parsed<kfp::ErrorMessage> e = kfp::parse_error(reply->second);
      return e ? e->code : -2;
    }
  }
  return -1;
}

inline kfp::Hello hello_for(const PinholeIntrinsics& K, const std::string& token = "") {
  return kfp::Hello{K, kfp::ImageFormat::kRgba8, kfp::Compression::kNone, token, "test"};
}

}  // namespace kf::server::test
