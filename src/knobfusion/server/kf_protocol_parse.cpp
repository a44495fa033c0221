// Parsers of the knobfusion protocol (docs/protocol.md). Every rejection names the field.
#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "knobfusion/server/compression.hpp"
#include "knobfusion/server/kf_protocol.hpp"

namespace kf::server::kfp {
namespace {

template <class T>
Parsed<T> fail(std::string why) {
  return Parsed<T>::failure(std::move(why));
}

bool read_string(ByteReader& r, std::size_t max_bytes, std::string& out) {
  std::uint16_t n;
  ByteSpan bytes;
  if (!r.u16(n) || n > max_bytes || !r.view(n, bytes)) return false;
  out.assign(bytes.begin(), bytes.end());
  return true;
}

bool printable(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 || c > 0x7e) return false;
  return true;
}

bool valid_compression(std::uint8_t c) {
  return c <= static_cast<std::uint8_t>(Compression::kZlib);
}

// Raw bytes of a blob: as sent, or inflated to exactly `size` bytes.
Parsed<Bytes> blob(ByteSpan stored, Compression compression, std::size_t size, const char* what) {
  if (compression == Compression::kZlib) {
    Parsed<Bytes> inflated = zlib_decompress_exact(stored, size);
    if (!inflated) return fail<Bytes>(fmt::format("{}: {}", what, inflated.error()));
    return inflated;
  }
  if (stored.size() != size)
    return fail<Bytes>(fmt::format("{}: {} bytes, expected {}", what, stored.size(), size));
  return Bytes(stored.begin(), stored.end());
}

float read_f32_le(const std::uint8_t* p) {
  std::uint32_t bits = static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                       static_cast<std::uint32_t>(p[2]) << 16 |
                       static_cast<std::uint32_t>(p[3]) << 24;
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}

}  // namespace

Parsed<Header> parse_header(ByteSpan bytes, std::uint32_t max_payload) {
  if (bytes.size() != kHeaderSize)
    return fail<Header>(fmt::format("header: {} bytes, expected {}", bytes.size(), kHeaderSize));
  if (!std::equal(kMagic.begin(), kMagic.end(), bytes.begin()))
    return fail<Header>("header: bad magic (not a knobfusion stream)");
  ByteReader r(bytes.subspan(4));
  std::uint16_t version, type;
  std::uint32_t size, reserved;
  Header h;
  r.u16(version), r.u16(type), r.u32(size), r.u32(reserved), r.u64(h.sequence);
  if (version != kVersion)
    return fail<Header>(
        fmt::format("header: protocol version {}, this server speaks {}", version, kVersion));
  if (type < static_cast<std::uint16_t>(MessageType::kHello) ||
      type > static_cast<std::uint16_t>(MessageType::kSaved))
    return fail<Header>(fmt::format("header: unknown message type {}", type));
  if (reserved != 0) return fail<Header>("header: reserved field is not zero");
  if (size > max_payload)
    return fail<Header>(
        fmt::format("header: payload of {} bytes exceeds the limit of {}", size, max_payload));
  h.type = static_cast<MessageType>(type);
  h.payload_size = size;
  return h;
}

Parsed<Hello> parse_hello(ByteSpan payload, const Limits& limits) {
  ByteReader r(payload);
  std::uint16_t w, h, reserved;
  std::uint8_t image, compression;
  Hello hello;
  PinholeIntrinsics& K = hello.K;
  if (!r.u16(w) || !r.u16(h) || !r.f32(K.fx) || !r.f32(K.fy) || !r.f32(K.cx) || !r.f32(K.cy) ||
      !r.u8(image) || !r.u8(compression) || !r.u16(reserved))
    return fail<Hello>("hello: truncated camera block");
  if (w == 0 || h == 0 || w > limits.max_width || h > limits.max_height)
    return fail<Hello>(fmt::format("hello: image size {}x{} outside 1x1 .. {}x{}", w, h,
                                   limits.max_width, limits.max_height));
  K.width = w, K.height = h;
  if (!(std::isfinite(K.fx) && K.fx > 0 && std::isfinite(K.fy) && K.fy > 0))
    return fail<Hello>("hello: focal lengths must be positive and finite");
  if (!std::isfinite(K.cx) || !std::isfinite(K.cy))
    return fail<Hello>("hello: principal point must be finite");
  if (image > static_cast<std::uint8_t>(ImageFormat::kRgba8))
    return fail<Hello>(fmt::format("hello: unknown reply image format {}", image));
  if (!valid_compression(compression))
    return fail<Hello>(fmt::format("hello: unknown reply compression {}", compression));
  if (reserved != 0) return fail<Hello>("hello: reserved field is not zero");
  hello.reply_image = static_cast<ImageFormat>(image);
  hello.reply_compression = static_cast<Compression>(compression);
  if (!read_string(r, kMaxTokenBytes, hello.token))
    return fail<Hello>(
        fmt::format("hello: token truncated or longer than {} bytes", kMaxTokenBytes));
  if (!read_string(r, kMaxNameBytes, hello.client_name) || !printable(hello.client_name))
    return fail<Hello>("hello: client name truncated, too long or not printable ASCII");
  if (r.remaining() != 0) return fail<Hello>("hello: trailing bytes");
  if (max_frame_payload(K) > limits.max_payload_bytes)
    return fail<Hello>(fmt::format("hello: a {}x{} frame may exceed the payload limit of {} bytes",
                                   w, h, limits.max_payload_bytes));
  return hello;
}

Parsed<HelloAck> parse_hello_ack(ByteSpan payload) {
  ByteReader r(payload);
  HelloAck ack;
  std::uint16_t reserved;
  if (!r.u32(ack.max_payload_bytes) || !r.u16(ack.queue_capacity) || !r.u16(reserved) ||
      !read_string(r, kMaxNameBytes, ack.server_name) || r.remaining() != 0)
    return fail<HelloAck>("hello ack: malformed");
  return ack;
}

Parsed<RgbdFrame> parse_frame(ByteSpan payload, const PinholeIntrinsics& K, std::uint64_t sequence,
                              const Limits& limits) {
  ByteReader r(payload);
  RgbdFrame frame;
  frame.index = static_cast<std::size_t>(sequence);
  std::uint8_t depth_format, depth_compression, color_format, color_compression;
  float scale;
  std::uint32_t depth_bytes, color_bytes;
  if (!r.f64(frame.timestamp_s) || !r.u8(depth_format) || !r.u8(depth_compression) ||
      !r.u8(color_format) || !r.u8(color_compression) || !r.f32(scale) || !r.u32(depth_bytes) ||
      !r.u32(color_bytes))
    return fail<RgbdFrame>("frame: truncated frame block");
  if (!std::isfinite(frame.timestamp_s)) return fail<RgbdFrame>("frame: timestamp is not finite");
  if (depth_format != static_cast<std::uint8_t>(DepthFormat::kUint16) &&
      depth_format != static_cast<std::uint8_t>(DepthFormat::kFloat32))
    return fail<RgbdFrame>(fmt::format("frame: unknown depth format {}", depth_format));
  if (!valid_compression(depth_compression) || !valid_compression(color_compression))
    return fail<RgbdFrame>("frame: unknown compression");
  if (color_format > static_cast<std::uint8_t>(ColorFormat::kRgb8))
    return fail<RgbdFrame>(fmt::format("frame: unknown colour format {}", color_format));
  const bool u16 = depth_format == static_cast<std::uint8_t>(DepthFormat::kUint16);
  if (u16 && !(std::isfinite(scale) && scale > 0 && scale < 1))
    return fail<RgbdFrame>("frame: depth scale must be in (0, 1) metres per unit");
  ByteSpan depth_stored, color_stored;
  if (!r.view(depth_bytes, depth_stored) || !r.view(color_bytes, color_stored))
    return fail<RgbdFrame>("frame: truncated depth or colour data");
  if (r.remaining() != 0) return fail<RgbdFrame>("frame: trailing bytes");
  if (color_format == 0 && color_bytes != 0)
    return fail<RgbdFrame>("frame: colour bytes without a colour format");
  if (payload.size() > limits.max_payload_bytes) return fail<RgbdFrame>("frame: too large");

  const std::size_t pixels = static_cast<std::size_t>(K.width) * K.height;
  Parsed<Bytes> depth = blob(depth_stored, static_cast<Compression>(depth_compression),
                             pixels * (u16 ? 2 : 4), "frame depth");
  if (!depth) return fail<RgbdFrame>(depth.error());
  frame.depth_m = DepthImage(K.width, K.height);
  const std::uint8_t* p = depth->data();
  for (std::size_t i = 0; i < pixels; ++i) {
    float d =
        u16 ? static_cast<float>(p[2 * i] | p[2 * i + 1] << 8) * scale : read_f32_le(p + 4 * i);
    frame.depth_m[i] = std::isfinite(d) && d > 0 ? d : 0.0f;
  }
  if (color_format == static_cast<std::uint8_t>(ColorFormat::kRgb8)) {
    Parsed<Bytes> color =
        blob(color_stored, static_cast<Compression>(color_compression), pixels * 3, "frame colour");
    if (!color) return fail<RgbdFrame>(color.error());
    ColorImage image(K.width, K.height);
    std::memcpy(image.data(), color->data(), pixels * 3);
    frame.color = std::move(image);
  }
  return frame;
}

Parsed<Result> parse_result(ByteSpan payload, const Limits& limits) {
  ByteReader r(payload);
  Result result;
  std::uint8_t status, format, compression, tracked;
  double t[7];
  std::uint16_t w, h;
  std::uint32_t image_bytes;
  if (!r.u8(status) || !r.u8(format) || !r.u8(compression) || !r.u8(tracked) ||
      !r.f32(result.process_ms) || !r.f32(result.queue_ms))
    return fail<Result>("result: truncated");
  for (double& v : t)
    if (!r.f64(v)) return fail<Result>("result: truncated pose");
  ByteSpan stored;
  if (!r.u16(w) || !r.u16(h) || !r.u32(image_bytes) || !r.view(image_bytes, stored) ||
      r.remaining() != 0)
    return fail<Result>("result: truncated or trailing image data");
  if (status > static_cast<std::uint8_t>(FrameStatus::kDropped) ||
      format > static_cast<std::uint8_t>(ImageFormat::kRgba8) || !valid_compression(compression))
    return fail<Result>("result: unknown status, image format or compression");
  if (w > limits.max_width || h > limits.max_height) return fail<Result>("result: image too large");
  result.status = static_cast<FrameStatus>(status);
  result.tracked = tracked != 0;
  result.T_W_C = pose_from_tum(t[0], t[1], t[2], t[3], t[4], t[5], t[6]);
  result.width = w, result.height = h;
  result.image_format = static_cast<ImageFormat>(format);
  if (result.image_format == ImageFormat::kRgba8) {
    Parsed<Bytes> image = blob(stored, static_cast<Compression>(compression),
                               static_cast<std::size_t>(w) * h * 4, "result image");
    if (!image) return fail<Result>(image.error());
    result.image = std::move(image.value());
  } else if (image_bytes != 0) {
    return fail<Result>("result: image bytes without an image format");
  }
  return result;
}

Parsed<ErrorMessage> parse_error(ByteSpan payload) {
  ByteReader r(payload);
  ErrorMessage e;
  if (!r.u16(e.code) || !read_string(r, kMaxErrorBytes, e.message) || r.remaining() != 0)
    return fail<ErrorMessage>("error message: malformed");
  return e;
}

Parsed<Saved> parse_saved(ByteSpan payload) {
  ByteReader r(payload);
  Saved s;
  std::uint8_t ok;
  if (!r.u8(ok) || ok > 1 || !r.u64(s.file_bytes) || !r.u64(s.frames) ||
      !read_string(r, kMaxErrorBytes, s.detail) || r.remaining() != 0)
    return fail<Saved>("saved message: malformed");
  s.ok = ok == 1;
  return s;
}

bool sequence_in_order(const std::optional<std::uint64_t>& previous, std::uint64_t next) {
  return !previous || next > *previous;
}

}  // namespace kf::server::kfp
