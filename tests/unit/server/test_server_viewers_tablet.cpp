// Eight concurrent browser-viewer streams and a viewer that never reads, while a producer
// streams: every viewer gets frames, fusion never waits. And the tablet protocol end to end:
// images back over UDP, malformed byte counts dropped.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "knobfusion/server/replay_client.hpp"
#include "knobfusion/server/tablet_protocol.hpp"
#include "server_fixture.hpp"
// After Eigen: httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's parameter names.
#include <httplib.h>

namespace kf::server::test {
namespace {

using ServerViewers = ServerFixture;

// Reads /events until `wanted` frame events arrived; returns the last event's JSON.
nlohmann::json read_events(int port, int wanted) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(20, 0);
  std::string buffer;
  nlohmann::json last;
  int events = 0;
  client.Get("/events", [&](const char* data, std::size_t n) {
    buffer.append(data, n);
    std::size_t end;
    while ((end = buffer.find("\n\n")) != std::string::npos) {
      const std::string event = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      const std::size_t data_at = event.find("data: ");
      if (event.rfind("event: frame", 0) == 0 && data_at != std::string::npos) {
        last = nlohmann::json::parse(event.substr(data_at + 6));
        ++events;
      }
    }
    return events < wanted;
  });
  last["events_received"] = events;
  return last;
}

TEST_F(ServerViewers, EightViewersAndAStalledOneNeverStallFusion) {
  // A viewer that asks for the stream and never reads: its socket buffer fills up.
  Socket stalled = connect_tcp("127.0.0.1", static_cast<std::uint16_t>(http_port()));
  const int tiny = 2048;
  setsockopt(stalled.fd(), SOL_SOCKET, SO_RCVBUF, &tiny, sizeof tiny);
  const std::string request = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
  write_all(stalled,
            ByteSpan(reinterpret_cast<const std::uint8_t*>(request.data()), request.size()), 2);

  constexpr int kViewers = 8;
  std::vector<nlohmann::json> last(kViewers);
  std::vector<std::thread> viewers;
  for (int v = 0; v < kViewers; ++v)
    viewers.emplace_back([&, v] { last[v] = read_events(http_port(), 3); });
  for (int wait = 0; wait < 200 && server_->context().hub.stats()["viewers"] < kViewers + 1; ++wait)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(server_->context().hub.stats()["viewers"], kViewers + 1);

  const auto sequence = small_sequence();
  ReplayOptions r;
  r.to = {"127.0.0.1", kf_port()};
  r.progress = false;
  const ReplaySummary summary = replay_kf(*sequence, r);
  for (std::thread& t : viewers) t.join();

  EXPECT_EQ(summary.results, sequence->size());
  EXPECT_LT(summary.median_ms, 2000) << "fusion waited for a viewer";
  for (const nlohmann::json& event : last) {
    EXPECT_EQ(event["events_received"], 3);
    EXPECT_EQ(event["image"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
    EXPECT_GE(event["trajectory_length"].get<int>(), 1);
    EXPECT_TRUE(event.contains("stage_ms"));
    EXPECT_TRUE(event.contains("fps"));
    EXPECT_TRUE(event.contains("dropped_blocks_total"));
  }
  EXPECT_EQ(server_->session().frames_processed(), sequence->size());

  httplib::Client client("127.0.0.1", http_port());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("viewer.js"), std::string::npos);
  auto png = client.Get("/render.png");
  ASSERT_TRUE(png);
  EXPECT_EQ(png->body.substr(1, 3), "PNG");
}

std::uint16_t free_udp_port() {
  Socket probe = bind_udp("127.0.0.1", 0);
  return local_port(probe);
}

TEST_F(ServerViewers, TabletProtocolReturnsImagesAndDropsBadCounts) {
  ServerOptions o = small_server_options(dir_.file("tablet_out"));
  o.tablet_image_port = free_udp_port();
  o.tablet_max_bytes = 12 * 100000;
  start(o);
  const auto sequence =
      open_input("synthetic:frames=4,width=160,height=120,noise=none,color=0", {});
  ReplayOptions r;
  r.to = {"127.0.0.1", tablet_port()};
  r.protocol = StreamProtocol::kTablet;
  r.udp_port = o.tablet_image_port;
  r.progress = false;
  r.frames = 2;
  ReplaySummary summary = replay_tablet(*sequence, r);
  EXPECT_EQ(summary.error, "");
  EXPECT_EQ(summary.results, 2u);
  EXPECT_EQ(summary.images, 2u);

  for (std::uint64_t bad : {13ull, 12ull * 100001}) {  // not whole points; over the limit
    wait_for_free_producer_slot();
    Socket s = connect_tcp("127.0.0.1", tablet_port());
    Bytes count;
    ByteWriter(count).u64(bad);
    write_all(s, count, 2);
    std::uint8_t byte;
    EXPECT_EQ(read_exact(s, &byte, 1, kNoStop, 5), IoStatus::kClosed);
  }
  wait_for_free_producer_slot();
  {  // disconnects in the middle of the points
    Socket s = connect_tcp("127.0.0.1", tablet_port());
    Bytes m = tablet::encode_points(std::vector<tablet::Point3f>(100, {0, 0, 1}));
    m.resize(m.size() / 2);
    write_all(s, m, 2);
  }
  wait_for_dropped_clients(3);  // the two bad counts and this one
  wait_for_free_producer_slot();
  r.first = 2;
  summary = replay_tablet(*sequence, r);
  EXPECT_EQ(summary.error, "");
  EXPECT_EQ(summary.images, 2u);
  EXPECT_EQ(server_->session().frames_processed(), 4u);
  EXPECT_GE(server_->context().stats()["clients_dropped"].get<int>(), 3);
}

}  // namespace
}  // namespace kf::server::test
