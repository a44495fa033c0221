// Encoders of the knobfusion protocol (docs/protocol.md).
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

#include "knobfusion/server/compression.hpp"
#include "knobfusion/server/kf_protocol.hpp"

namespace kf::server::kfp {
namespace {

Bytes with_header(MessageType type, std::uint64_t sequence, const Bytes& payload) {
  Bytes out;
  out.reserve(kHeaderSize + payload.size());
  ByteWriter w(out);
  w.bytes(ByteSpan(kMagic));
  w.u16(kVersion);
  w.u16(static_cast<std::uint16_t>(type));
  w.u32(static_cast<std::uint32_t>(payload.size()));
  w.u32(0);
  w.u64(sequence);
  w.bytes(payload);
  return out;
}

void write_string(ByteWriter& w, const std::string& s, std::size_t max_bytes) {
  const std::size_t n = std::min(s.size(), max_bytes);
  w.u16(static_cast<std::uint16_t>(n));
  w.bytes(ByteSpan(reinterpret_cast<const std::uint8_t*>(s.data()), n));
}

void write_blob(ByteWriter& w, ByteSpan raw, Compression compression) {
  if (compression == Compression::kZlib) {
    const Bytes packed = zlib_compress(raw);
    w.u32(static_cast<std::uint32_t>(packed.size()));
    w.bytes(packed);
  } else {
    w.u32(static_cast<std::uint32_t>(raw.size()));
    w.bytes(raw);
  }
}

}  // namespace

std::uint64_t max_frame_payload(const PinholeIntrinsics& K) {
  const std::uint64_t raw = static_cast<std::uint64_t>(K.width) * K.height * (4 + 3);
  return raw + raw / 1000 + 1024;  // zlib's expansion bound is 0.03% + a few bytes per blob
}

Bytes encode_hello(const Hello& hello) {
  Bytes payload;
  ByteWriter w(payload);
  w.u16(static_cast<std::uint16_t>(hello.K.width));
  w.u16(static_cast<std::uint16_t>(hello.K.height));
  w.f32(hello.K.fx), w.f32(hello.K.fy), w.f32(hello.K.cx), w.f32(hello.K.cy);
  w.u8(static_cast<std::uint8_t>(hello.reply_image));
  w.u8(static_cast<std::uint8_t>(hello.reply_compression));
  w.u16(0);
  write_string(w, hello.token, kMaxTokenBytes);
  write_string(w, hello.client_name, kMaxNameBytes);
  return with_header(MessageType::kHello, 0, payload);
}

Bytes encode_hello_ack(const HelloAck& ack) {
  Bytes payload;
  ByteWriter w(payload);
  w.u32(ack.max_payload_bytes);
  w.u16(ack.queue_capacity);
  w.u16(0);
  write_string(w, ack.server_name, kMaxNameBytes);
  return with_header(MessageType::kHelloAck, 0, payload);
}

Bytes encode_frame(const RgbdFrame& frame, std::uint64_t sequence, const FrameEncoding& e) {
  const std::size_t pixels = frame.depth_m.size();
  Bytes depth;
  if (e.depth == DepthFormat::kUint16) {
    depth.resize(pixels * 2);
    for (std::size_t i = 0; i < pixels; ++i) {
      const float units = std::round(frame.depth_m[i] / e.depth_scale_m);
      const auto v = static_cast<std::uint16_t>(std::clamp(units, 0.0f, 65535.0f));
      depth[2 * i] = static_cast<std::uint8_t>(v),
                depth[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
    }
  } else {
    depth.resize(pixels * 4);
    for (std::size_t i = 0; i < pixels; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, &frame.depth_m[i], 4);
      for (int b = 0; b < 4; ++b) depth[4 * i + b] = static_cast<std::uint8_t>(bits >> (8 * b));
    }
  }
  const bool color = e.color && frame.color && frame.color->size() == pixels;
  Bytes payload;
  ByteWriter w(payload);
  w.f64(frame.timestamp_s);
  w.u8(static_cast<std::uint8_t>(e.depth));
  w.u8(static_cast<std::uint8_t>(e.depth_compression));
  w.u8(static_cast<std::uint8_t>(color ? ColorFormat::kRgb8 : ColorFormat::kNone));
  w.u8(static_cast<std::uint8_t>(color ? e.color_compression : Compression::kNone));
  w.f32(e.depth == DepthFormat::kUint16 ? e.depth_scale_m : 1.0f);
  // Sizes come first, then the blobs: compress both before writing the sizes.
  const Bytes depth_stored =
      e.depth_compression == Compression::kZlib ? zlib_compress(depth) : depth;
  Bytes color_stored;
  if (color) {
    ByteSpan rgb(reinterpret_cast<const std::uint8_t*>(frame.color->data()), pixels * 3);
    color_stored = e.color_compression == Compression::kZlib ? zlib_compress(rgb)
                                                             : Bytes(rgb.begin(), rgb.end());
  }
  w.u32(static_cast<std::uint32_t>(depth_stored.size()));
  w.u32(static_cast<std::uint32_t>(color_stored.size()));
  w.bytes(depth_stored);
  w.bytes(color_stored);
  return with_header(MessageType::kFrame, sequence, payload);
}

Bytes encode_result(std::uint64_t sequence, const Result& r, ByteSpan image,
                    Compression image_compression) {
  Bytes payload;
  ByteWriter w(payload);
  const bool has_image = !image.empty();
  w.u8(static_cast<std::uint8_t>(r.status));
  w.u8(static_cast<std::uint8_t>(has_image ? ImageFormat::kRgba8 : ImageFormat::kNone));
  w.u8(static_cast<std::uint8_t>(has_image ? image_compression : Compression::kNone));
  w.u8(r.tracked ? 1 : 0);
  w.f32(r.process_ms), w.f32(r.queue_ms);
  const Eigen::Vector3d t = r.T_W_C.translation();
  const Eigen::Quaterniond q(r.T_W_C.rotation());
  for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) w.f64(v);
  w.u16(static_cast<std::uint16_t>(has_image ? r.width : 0));
  w.u16(static_cast<std::uint16_t>(has_image ? r.height : 0));
  if (has_image) {
    write_blob(w, image, image_compression);
  } else {
    w.u32(0);
  }
  return with_header(MessageType::kResult, sequence, payload);
}

Bytes encode_error(const ErrorMessage& error) {
  Bytes payload;
  ByteWriter w(payload);
  w.u16(error.code);
  write_string(w, error.message, kMaxErrorBytes);
  return with_header(MessageType::kError, 0, payload);
}

Bytes encode_bye() {
  return with_header(MessageType::kBye, 0, {});
}

Bytes encode_save(std::uint64_t request) {
  return with_header(MessageType::kSave, request, {});
}

Bytes encode_saved(std::uint64_t request, const Saved& saved) {
  Bytes payload;
  ByteWriter w(payload);
  w.u8(saved.ok ? 1 : 0);
  w.u64(saved.file_bytes);
  w.u64(saved.frames);
  write_string(w, saved.detail, kMaxErrorBytes);
  return with_header(MessageType::kSaved, request, payload);
}

const char* to_string(MessageType type) {
  switch (type) {
    case MessageType::kHello:
      return "HELLO";
    case MessageType::kHelloAck:
      return "HELLO_ACK";
    case MessageType::kFrame:
      return "FRAME";
    case MessageType::kResult:
      return "RESULT";
    case MessageType::kBye:
      return "BYE";
    case MessageType::kError:
      return "ERROR";
    case MessageType::kSave:
      return "SAVE";
    case MessageType::kSaved:
      return "SAVED";
  }
  return "?";
}

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::kFused:
      return "fused";
    case FrameStatus::kTrackingFailed:
      return "tracking_failed";
    case FrameStatus::kSkipped:
      return "skipped";
    case FrameStatus::kDropped:
      return "dropped";
  }
  return "?";
}

}  // namespace kf::server::kfp
