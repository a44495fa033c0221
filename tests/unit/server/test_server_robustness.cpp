// The server under bad clients: garbage, oversized, truncated and out-of-order messages, a
// client that disconnects mid-frame, a second producer, a wrong token. Each such client is
// dropped; the map is kept and the next good client is served.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <thread>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/trajectory_io.hpp"
#include "knobfusion/server/replay_client.hpp"
#include "server_fixture.hpp"

namespace kf::server::test {
namespace {

using namespace kfp;

ReplayOptions replay_options(std::uint16_t port, std::size_t first, std::size_t frames) {
  ReplayOptions r;
  r.to = {"127.0.0.1", port};
  r.first = first;
  r.frames = frames;
  r.progress = false;
  r.result_timeout_s = 10;
  return r;
}

void send_bytes(const Socket& s, const Bytes& bytes) {
  ASSERT_EQ(write_all(s, bytes, 5), IoStatus::kOk);
}

using ServerRobustness = ServerFixture;

TEST_F(ServerRobustness, BadClientsAreDroppedAndTheMapIsKept) {
  const auto sequence = small_sequence();
  const PinholeIntrinsics K = sequence->intrinsics();
  ReplaySummary first = replay_kf(*sequence, replay_options(kf_port(), 0, 3));
  EXPECT_EQ(first.error, "");
  EXPECT_EQ(first.results, 3u);
  EXPECT_EQ(first.images, 3u);

  {  // garbage instead of a header
    Socket s = connect_kf();
    Bytes garbage(100);
    std::mt19937 rng(1);
    for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
    send_bytes(s, garbage);
    EXPECT_EQ(error_code_of(s), kErrorMalformed);
  }
  wait_for_free_producer_slot();
  {  // a frame header announcing 2 GiB
    Socket s = connect_kf();
    send_bytes(s, encode_hello(hello_for(K)));
    Bytes header = encode_bye();
    header[6] = static_cast<std::uint8_t>(MessageType::kFrame);
    header[11] = 0x80;  // payload_size = 2^31
    header[16] = 100;   // sequence
    send_bytes(s, header);
    EXPECT_EQ(error_code_of(s), kErrorTooLarge);
  }
  wait_for_free_producer_slot();
  {  // a truncated HELLO, then gone
    Socket s = connect_kf();
    const Bytes hello = encode_hello(hello_for(K));
    send_bytes(s, Bytes(hello.begin(), hello.begin() + 30));
  }
  wait_for_free_producer_slot();
  {  // disconnects in the middle of a frame
    Socket s = connect_kf();
    send_bytes(s, encode_hello(hello_for(K)));
    const Bytes frame = encode_frame(sequence->load(3), 3, {});
    send_bytes(s, Bytes(frame.begin(), frame.begin() + frame.size() / 2));
    ASSERT_TRUE(read_reply(s));  // the HELLO_ACK
  }
  wait_for_free_producer_slot();
  {  // frame counters going backwards
    Socket s = connect_kf();
    send_bytes(s, encode_hello(hello_for(K)));
    send_bytes(s, encode_frame(sequence->load(3), 9, {}));
    send_bytes(s, encode_frame(sequence->load(4), 8, {}));
    EXPECT_EQ(error_code_of(s), kErrorOutOfOrder);
  }
  wait_for_free_producer_slot();
  {  // a malformed frame body (depth blob of the wrong size)
    Socket s = connect_kf();
    PinholeIntrinsics wrong = K;
    wrong.width -= 1;
    send_bytes(s, encode_hello(hello_for(K)));
    RgbdFrame f = sequence->load(3);
    f.depth_m = DepthImage(wrong.width, wrong.height, 1.0f);
    send_bytes(s, encode_frame(f, 20, {}));
    EXPECT_EQ(error_code_of(s), kErrorMalformed);
  }
  wait_for_free_producer_slot();
  {  // a timestamp before the session's last frame (the trajectory must stay ordered)
    Socket s = connect_kf();
    send_bytes(s, encode_hello(hello_for(K)));
    send_bytes(s, encode_frame(sequence->load(1), 50, {}));
    EXPECT_EQ(error_code_of(s), kErrorOutOfOrder);
  }
  wait_for_free_producer_slot();

  // Frame 3 came from the out-of-order client; the good client goes on from frame 4.
  ReplaySummary second = replay_kf(*sequence, replay_options(kf_port(), 4, 4));
  EXPECT_EQ(second.error, "");
  EXPECT_EQ(second.results, 4u);
  EXPECT_EQ(second.images, 4u);
  // 3 + 4 good frames and the out-of-order client's first one.
  EXPECT_EQ(server_->session().frames_processed(), 8u);
  EXPECT_GE(server_->context().stats()["clients_dropped"].get<int>(), 5);

  const std::string out = server_->stop();
  EXPECT_EQ(read_tum_trajectory(out + "/trajectory.txt").size(), 8u);
  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  EXPECT_EQ(report["server"]["frames_processed"], 8);
  EXPECT_EQ(report["frames"]["fused"], 8);
  EXPECT_TRUE(std::filesystem::exists(out + "/render.png"));
}

TEST_F(ServerRobustness, OneProducerAtATimeAndOneCamera) {
  const auto sequence = small_sequence();
  const PinholeIntrinsics K = sequence->intrinsics();
  Socket first = connect_kf();
  send_bytes(first, encode_hello(hello_for(K)));
  auto ack = read_reply(first);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->first.type, MessageType::kHelloAck);
  {
    Socket second = connect_kf();
    send_bytes(second, encode_hello(hello_for(K)));
    EXPECT_EQ(error_code_of(second), kErrorBusy);
  }
  send_bytes(first, encode_bye());
  while (auto reply = read_reply(first))
    if (reply->first.type == MessageType::kBye) break;
  first.close();
  PinholeIntrinsics other = K;
  other.fx += 1;
  for (int attempt = 0; attempt < 50; ++attempt) {  // the first producer's slot frees shortly
    Socket third = connect_kf();
    send_bytes(third, encode_hello(hello_for(other)));
    const int code = error_code_of(third);
    if (code == kErrorBusy) continue;
    EXPECT_EQ(code, kErrorCameraMismatch);
    return;
  }
  FAIL() << "the producer slot was never released";
}

TEST_F(ServerRobustness, TokenIsRequiredWhenConfigured) {
  ServerOptions o = small_server_options(dir_.file("token_out"));
  o.token = "s3cret";
  start(o);
  const PinholeIntrinsics K = small_sequence()->intrinsics();
  {
    Socket s = connect_kf();
    send_bytes(s, encode_hello(hello_for(K, "wrong")));
    EXPECT_EQ(error_code_of(s), kErrorUnauthorized);
  }
  Socket s = connect_kf();
  send_bytes(s, encode_hello(hello_for(K, "s3cret")));
  auto ack = read_reply(s);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->first.type, MessageType::kHelloAck);

  ServerOptions open = small_server_options(dir_.file("open_out"));
  open.host = "0.0.0.0";
  EXPECT_THROW(check_bind_policy(open), kf::Error);
  open.token = "x";
  EXPECT_NO_THROW(check_bind_policy(open));
}

TEST_F(ServerRobustness, AFullQueueDropsFramesButAnswersEveryOne) {
  ServerOptions o = small_server_options(dir_.file("queue_out"));
  o.session.queue_capacity = 1;
  start(o);
  const auto sequence = small_sequence();
  Socket s = connect_kf();
  send_bytes(s, encode_hello(hello_for(sequence->intrinsics())));
  ASSERT_TRUE(read_reply(s));
  RgbdFrame frame = sequence->load(0);
  constexpr int kFrames = 30;
  Bytes burst;
  for (int i = 0; i < kFrames; ++i) {
    frame.timestamp_s = 0.01 * i;
    const Bytes m = encode_frame(frame, static_cast<std::uint64_t>(i), {});
    burst.insert(burst.end(), m.begin(), m.end());
  }
  // Send while reading: a client that sends 30 frames before reading any answer fills both
  // sockets' buffers (the answers carry 300 KB images) and the two sides wait on each other.
  std::thread sender([&] {
    send_bytes(s, burst);
    send_bytes(s, encode_bye());
  });
  int results = 0, dropped = 0;
  while (auto reply = read_reply(s)) {
    if (reply->first.type == MessageType::kBye) break;
    EXPECT_EQ(reply->first.type, MessageType::kResult);
    if (reply->first.type != MessageType::kResult) break;
    Parsed<Result> r = parse_result(reply->second, Limits{});
    EXPECT_TRUE(r) << r.error();
    if (!r) break;
    ++results;
    if (r->status == FrameStatus::kDropped) ++dropped;
  }
  sender.join();
  EXPECT_EQ(results, kFrames);
  EXPECT_GT(dropped, 0);
  EXPECT_EQ(server_->session().frames_dropped(), static_cast<std::size_t>(dropped));
  EXPECT_EQ(server_->session().frames_processed() + dropped, static_cast<std::size_t>(kFrames));
}

TEST_F(ServerRobustness, AProducerThatDoesNotReadIsStillFusedAndItsResultsCounted) {
  ServerOptions o = small_server_options(dir_.file("unread_out"));
  o.session.queue_capacity = 64;
  // A fixed send buffer: with the kernel's autotuning (tcp_wmem's maximum differs between
  // machines) all 400 replies could wait in socket buffers and none in the outbox.
  o.reply_send_buffer_bytes = 4096;
  start(o);
  const auto sequence = small_sequence();
  // A small receive window (set before connecting, so that it is the one advertised): the
  // server's writes block after a few results.
  Socket s(::socket(AF_INET, SOCK_STREAM, 0));
  const int window = 4096;
  ASSERT_EQ(setsockopt(s.fd(), SOL_SOCKET, SO_RCVBUF, &window, sizeof window), 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(kf_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(s.fd(), reinterpret_cast<const sockaddr*>(&to), sizeof to), 0);
  send_bytes(s, encode_hello(hello_for(sequence->intrinsics())));
  ASSERT_TRUE(read_reply(s));
  RgbdFrame frame = sequence->load(0);
  constexpr std::size_t kFrames = 400;
  for (std::size_t i = 0; i < kFrames; ++i) {  // every frame sent, not one answer read
    frame.timestamp_s = 0.01 * static_cast<double>(i);
    send_bytes(s, encode_frame(frame, i, {}));
  }
  // The session went on: every frame reached the worker while the client read nothing.
  for (int i = 0;
       i < 1000 &&
       server_->session().frames_processed() + server_->session().frames_dropped() < kFrames;
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server_->session().frames_processed() + server_->session().frames_dropped(), kFrames);
  send_bytes(s, encode_bye());
  std::size_t results = 0;
  bool bye = false;
  while (auto reply = read_reply(s)) {
    if (reply->first.type == MessageType::kBye) {
      bye = true;
      break;
    }
    ASSERT_EQ(reply->first.type, MessageType::kResult);
    ++results;
  }
  EXPECT_TRUE(bye) << "the connection was closed instead of finished";
  EXPECT_LT(results, kFrames);
  wait_for_free_producer_slot();
  const nlohmann::json stats = server_->context().stats();
  EXPECT_EQ(stats["clients_dropped"].get<int>(), 0) << stats.dump();
  EXPECT_EQ(results + stats["results_dropped_unread"].get<std::size_t>(), kFrames)
      << "every frame is answered or counted";
}

}  // namespace
}  // namespace kf::server::test
