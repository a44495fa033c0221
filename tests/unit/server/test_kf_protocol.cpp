// The knobfusion protocol's parsers and encoders: round trips and every rejection.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "knobfusion/server/compression.hpp"
#include "knobfusion/server/kf_protocol.hpp"

namespace kf::server::kfp {
namespace {

const PinholeIntrinsics kK{8, 6, 10.f, 11.f, 3.5f, 2.5f};

ByteSpan payload_of(const Bytes& message) {
  return ByteSpan(message).subspan(kHeaderSize);
}
ByteSpan header_of(const Bytes& message) {
  return ByteSpan(message).first(kHeaderSize);
}

RgbdFrame test_frame() {
  RgbdFrame f;
  f.timestamp_s = 12.25;
  f.depth_m = DepthImage(kK.width, kK.height);
  for (std::size_t i = 0; i < f.depth_m.size(); ++i) f.depth_m[i] = 0.5f + 0.013f * i;
  f.depth_m[3] = 0;
  ColorImage c(kK.width, kK.height);
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = {std::uint8_t(i), std::uint8_t(2 * i), 7};
  f.color = c;
  return f;
}

TEST(KfProtocol, HeaderRoundTripAndRejections) {
  const Bytes bye = encode_bye();
  ASSERT_EQ(bye.size(), kHeaderSize);
  Parsed<Header> h = parse_header(header_of(bye), 100);
  ASSERT_TRUE(h) << h.error();
  EXPECT_EQ(h->type, MessageType::kBye);
  EXPECT_EQ(h->payload_size, 0u);

  Bytes bad = bye;
  bad[0] = 'X';
  EXPECT_NE(parse_header(bad, 100).error().find("magic"), std::string::npos);
  bad = bye;
  bad[4] = 9;  // version
  EXPECT_NE(parse_header(bad, 100).error().find("version"), std::string::npos);
  bad = bye;
  bad[6] = 77;  // type
  EXPECT_NE(parse_header(bad, 100).error().find("unknown message type"), std::string::npos);
  bad = bye;
  bad[12] = 1;  // reserved
  EXPECT_NE(parse_header(bad, 100).error().find("reserved"), std::string::npos);
  bad = bye;
  bad[8] = 0xff, bad[9] = 0xff, bad[10] = 0xff;  // payload size 16 MiB
  EXPECT_NE(parse_header(bad, 1000).error().find("exceeds"), std::string::npos);
  EXPECT_FALSE(parse_header(ByteSpan(bye).first(10), 100));
}

TEST(KfProtocol, HelloRoundTrip) {
  const Hello in{kK, ImageFormat::kRgba8, Compression::kZlib, "secret", "tester"};
  const Bytes m = encode_hello(in);
  Parsed<Header> h = parse_header(header_of(m), kMaxHelloPayload);
  ASSERT_TRUE(h) << h.error();
  Parsed<Hello> out = parse_hello(payload_of(m), Limits{});
  ASSERT_TRUE(out) << out.error();
  EXPECT_EQ(out->K, kK);
  EXPECT_EQ(out->reply_compression, Compression::kZlib);
  EXPECT_EQ(out->token, "secret");
  EXPECT_EQ(out->client_name, "tester");
}

TEST(KfProtocol, HelloRejectsBadCameraAndStrings) {
  auto reject = [](Hello hello, const Limits& limits, const std::string& word) {
    const Bytes m = encode_hello(hello);
    Parsed<Hello> out = parse_hello(payload_of(m), limits);
    EXPECT_FALSE(out);
    EXPECT_NE(out.error().find(word), std::string::npos) << out.error();
  };
  Hello h{kK, ImageFormat::kRgba8, Compression::kNone, "", "x"};
  Limits small;
  small.max_width = 4;
  reject(h, small, "image size");
  Hello zero = h;
  zero.K.width = 0;
  reject(zero, Limits{}, "image size");
  Hello nan = h;
  nan.K.fx = std::numeric_limits<float>::quiet_NaN();
  reject(nan, Limits{}, "focal");
  Hello inf = h;
  inf.K.cy = std::numeric_limits<float>::infinity();
  reject(inf, Limits{}, "principal");
  Hello name = h;
  name.client_name = "bad\x01name";
  reject(name, Limits{}, "client name");
  Limits tiny_payload;
  tiny_payload.max_payload_bytes = 100;
  reject(h, tiny_payload, "payload limit");

  const Bytes m = encode_hello(h);
  for (std::size_t n = 0; n + kHeaderSize < m.size(); ++n)
    EXPECT_FALSE(parse_hello(payload_of(m).first(n), Limits{})) << "truncated at " << n;
  Bytes trailing(m.begin() + kHeaderSize, m.end());
  trailing.push_back(0);
  EXPECT_NE(parse_hello(trailing, Limits{}).error().find("trailing"), std::string::npos);
}

TEST(KfProtocol, FrameRoundTripFloatDepthAndColour) {
  const RgbdFrame in = test_frame();
  for (Compression c : {Compression::kNone, Compression::kZlib}) {
    FrameEncoding e;
    e.depth_compression = c;
    e.color = true;
    e.color_compression = c;
    const Bytes m = encode_frame(in, 42, e);
    Parsed<Header> h = parse_header(header_of(m), 1 << 20);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->sequence, 42u);
    Parsed<RgbdFrame> out = parse_frame(payload_of(m), kK, 42, Limits{});
    ASSERT_TRUE(out) << out.error();
    EXPECT_EQ(out->index, 42u);
    EXPECT_EQ(out->timestamp_s, in.timestamp_s);
    EXPECT_EQ(out->depth_m.pixels(), in.depth_m.pixels());  // float32 is lossless
    ASSERT_TRUE(out->color);
    EXPECT_EQ(out->color->at(5, 2).g, in.color->at(5, 2).g);
  }
}

TEST(KfProtocol, FrameUint16DepthIsScaled) {
  const RgbdFrame in = test_frame();
  FrameEncoding e;
  e.depth = DepthFormat::kUint16;
  e.depth_scale_m = 0.001f;
  const Bytes m = encode_frame(in, 1, e);
  Parsed<RgbdFrame> out = parse_frame(payload_of(m), kK, 1, Limits{});
  ASSERT_TRUE(out) << out.error();
  for (std::size_t i = 0; i < in.depth_m.size(); ++i)
    EXPECT_NEAR(out->depth_m[i], in.depth_m[i], 0.0005f + 1e-6f);
  EXPECT_FALSE(out->color);
}

TEST(KfProtocol, FrameInvalidDepthBecomesZero) {
  RgbdFrame in = test_frame();
  in.depth_m[0] = std::numeric_limits<float>::quiet_NaN();
  in.depth_m[1] = -2.0f;
  in.depth_m[2] = std::numeric_limits<float>::infinity();
  Parsed<RgbdFrame> out = parse_frame(payload_of(encode_frame(in, 0, {})), kK, 0, Limits{});
  ASSERT_TRUE(out);
  EXPECT_EQ(out->depth_m[0], 0.0f);
  EXPECT_EQ(out->depth_m[1], 0.0f);
  EXPECT_EQ(out->depth_m[2], 0.0f);
}

TEST(KfProtocol, FrameRejectsWrongSizesAndCorruption) {
  const Bytes m = encode_frame(test_frame(), 0, {});
  const Bytes payload(m.begin() + kHeaderSize, m.end());
  // The same frame against a larger camera: the depth blob is too short.
  PinholeIntrinsics bigger = kK;
  bigger.width = 9;
  EXPECT_NE(parse_frame(payload, bigger, 0, Limits{}).error().find("expected"), std::string::npos);
  for (std::size_t n = 0; n < payload.size(); n += 7)
    EXPECT_FALSE(parse_frame(ByteSpan(payload).first(n), kK, 0, Limits{}));
  Bytes bad_format = payload;
  bad_format[8] = 9;
  EXPECT_NE(parse_frame(bad_format, kK, 0, Limits{}).error().find("depth format"),
            std::string::npos);
  Bytes nan_time = payload;
  for (int i = 0; i < 8; ++i) nan_time[i] = 0xff;
  EXPECT_NE(parse_frame(nan_time, kK, 0, Limits{}).error().find("timestamp"), std::string::npos);

  FrameEncoding zlib;
  zlib.depth_compression = Compression::kZlib;
  Bytes packed = encode_frame(test_frame(), 0, zlib);
  packed[kHeaderSize + 24 + 3] ^= 0x5a;  // inside the deflate stream
  EXPECT_FALSE(parse_frame(ByteSpan(packed).subspan(kHeaderSize), kK, 0, Limits{}));
}

TEST(KfProtocol, DecompressionIsBoundedByTheFrameSize) {
  const Bytes zeros(1 << 20, 0);  // 1 MiB of zeros deflates to about 1 KiB
  const Bytes bomb = zlib_compress(zeros);
  ASSERT_LT(bomb.size(), 5000u);
  Parsed<Bytes> out = zlib_decompress_exact(bomb, 1000);
  EXPECT_FALSE(out);
  EXPECT_NE(out.error().find("more than"), std::string::npos) << out.error();
  EXPECT_TRUE(zlib_decompress_exact(bomb, zeros.size()));
  EXPECT_FALSE(zlib_decompress_exact(ByteSpan(bomb).first(bomb.size() / 2), zeros.size()));
  EXPECT_FALSE(zlib_decompress_exact(zeros, 10));  // not a zlib stream at all
}

TEST(KfProtocol, ResultRoundTripWithImage) {
  Result r;
  r.status = FrameStatus::kTrackingFailed;
  r.tracked = false;
  r.process_ms = 12.5f;
  r.T_W_C = pose_from_tum(1, 2, 3, 0, 0, std::sin(0.3), std::cos(0.3));
  r.width = 4, r.height = 2;
  Bytes image(4 * 2 * 4);
  for (std::size_t i = 0; i < image.size(); ++i) image[i] = static_cast<std::uint8_t>(i * 7);
  for (Compression c : {Compression::kNone, Compression::kZlib}) {
    const Bytes m = encode_result(9, r, image, c);
    Parsed<Result> out = parse_result(payload_of(m), Limits{});
    ASSERT_TRUE(out) << out.error();
    EXPECT_EQ(out->status, FrameStatus::kTrackingFailed);
    EXPECT_FLOAT_EQ(out->process_ms, 12.5f);
    EXPECT_TRUE(out->T_W_C.isApprox(r.T_W_C, 1e-12));
    EXPECT_EQ(out->image, image);
  }
  const Bytes no_image = encode_result(9, r, {}, Compression::kNone);
  Parsed<Result> out = parse_result(payload_of(no_image), Limits{});
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->image.empty());
}

TEST(KfProtocol, ErrorAndAckRoundTrip) {
  Parsed<ErrorMessage> e = parse_error(payload_of(encode_error({kErrorBusy, "busy now"})));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, kErrorBusy);
  EXPECT_EQ(e->message, "busy now");
  Parsed<HelloAck> a = parse_hello_ack(payload_of(encode_hello_ack({1234, 2, "srv"})));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->max_payload_bytes, 1234u);
  EXPECT_EQ(a->server_name, "srv");
}

TEST(KfProtocol, SaveAndSavedRoundTrip) {
  const Bytes save = encode_save(7);
  Parsed<Header> h = parse_header(ByteSpan(save.data(), kHeaderSize), 0);
  ASSERT_TRUE(h) << h.error();
  EXPECT_EQ(h->type, MessageType::kSave);
  EXPECT_EQ(h->sequence, 7u);
  EXPECT_EQ(h->payload_size, 0u);

  const Bytes saved = encode_saved(7, {true, 123456789012ull, 400, "out/serve/map.kfmap"});
  Parsed<Saved> s = parse_saved(payload_of(saved));
  ASSERT_TRUE(s) << s.error();
  EXPECT_TRUE(s->ok);
  EXPECT_EQ(s->file_bytes, 123456789012ull);
  EXPECT_EQ(s->frames, 400u);
  EXPECT_EQ(s->detail, "out/serve/map.kfmap");
  Parsed<Saved> failed = parse_saved(payload_of(encode_saved(8, {false, 0, 0, "disk full"})));
  ASSERT_TRUE(failed);
  EXPECT_FALSE(failed->ok);
  EXPECT_EQ(failed->detail, "disk full");

  const ByteSpan payload = payload_of(saved);
  EXPECT_FALSE(parse_saved(payload.first(payload.size() - 1)));
  Bytes bad_flag(payload.begin(), payload.end());
  bad_flag[0] = 2;
  EXPECT_FALSE(parse_saved(bad_flag));
}

TEST(KfProtocol, SequenceMustIncrease) {
  EXPECT_TRUE(sequence_in_order(std::nullopt, 0));
  EXPECT_TRUE(sequence_in_order(3, 4));
  EXPECT_TRUE(sequence_in_order(3, 100));
  EXPECT_FALSE(sequence_in_order(3, 3));
  EXPECT_FALSE(sequence_in_order(3, 2));
}

}  // namespace
}  // namespace kf::server::kfp
