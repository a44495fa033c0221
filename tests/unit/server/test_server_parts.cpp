// Small parts of the server: the drop-oldest queue, endpoints, base64, the embedded viewer.
#include <gtest/gtest.h>

#include <algorithm>

#include "knobfusion/server/base64.hpp"
#include "knobfusion/server/bounded_queue.hpp"
#include "knobfusion/server/http_viewer.hpp"
#include "knobfusion/server/kf_outbox.hpp"
#include "knobfusion/server/socket.hpp"

namespace kf::server {
namespace {

TEST(BoundedQueue, DropsTheOldestWhenFull) {
  BoundedQueue<int> q(2);
  EXPECT_FALSE(q.push(1));
  EXPECT_FALSE(q.push(2));
  const std::optional<int> dropped = q.push(3);
  ASSERT_TRUE(dropped);
  EXPECT_EQ(*dropped, 1);
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(1)).value(), 2);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(1)).value(), 3);
  EXPECT_FALSE(q.pop(std::chrono::milliseconds(1)));
}

TEST(KfOutbox, DropsTheOldestResultsButNeverTheOtherReplies) {
  KfOutbox outbox;
  const auto image = std::make_shared<const RgbaImage>(4, 3);
  outbox.push_raw(Bytes{1, 2, 3});
  constexpr std::size_t kSent = KfOutbox::kMaxResults + 10;
  for (std::size_t i = 0; i < kSent; ++i) {
    ProcessedFrame f;
    f.sequence = i;
    f.image = image;
    outbox.deliver(f);
  }
  outbox.push_raw(Bytes{4});
  outbox.close();
  EXPECT_EQ(outbox.delivered(), kSent);
  EXPECT_EQ(outbox.results_dropped(), 10u);
  std::vector<std::uint64_t> sequences;
  std::size_t raw = 0, images = 0;
  while (std::optional<KfOutbox::Item> item = outbox.next()) {
    if (!item->frame) {
      ++raw;
      continue;
    }
    sequences.push_back(item->frame->sequence);
    if (item->frame->image) ++images;
  }
  EXPECT_EQ(raw, 2u);
  ASSERT_EQ(sequences.size(), KfOutbox::kMaxResults);
  EXPECT_EQ(sequences.front(), 10u);  // the oldest ten went
  EXPECT_EQ(sequences.back(), kSent - 1);
  EXPECT_TRUE(std::is_sorted(sequences.begin(), sequences.end()));
  // At most kMaxImages images wait at once; the other results went without theirs.
  EXPECT_LE(images, KfOutbox::kMaxImages);
  EXPECT_GE(outbox.images_omitted(), kSent - KfOutbox::kMaxResults);
}

TEST(Endpoint, ParsesHostAndPort) {
  const auto e = parse_endpoint("127.0.0.1:4530");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->host, "127.0.0.1");
  EXPECT_EQ(e->port, 4530);
  EXPECT_FALSE(parse_endpoint("nohost"));
  EXPECT_FALSE(parse_endpoint("h:"));
  EXPECT_FALSE(parse_endpoint(":80"));
  EXPECT_FALSE(parse_endpoint("h:70000"));
  EXPECT_FALSE(parse_endpoint("h:12a"));
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("192.168.1.2"));
}

TEST(Base64, MatchesRfc4648Vectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
}

TEST(WebFiles, TheViewerIsEmbedded) {
  EXPECT_NE(web_file("index.html").find("viewer.js"), std::string::npos);
  EXPECT_NE(web_file("viewer.js").find("EventSource"), std::string::npos);
  EXPECT_FALSE(web_file("viewer.css").empty());
  EXPECT_TRUE(web_file("../secret").empty());
}

}  // namespace
}  // namespace kf::server
