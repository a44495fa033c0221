#pragma once
// The knobfusion streaming protocol, version 1 (docs/protocol.md is the specification). Every
// message is a 24-byte header followed by `payload_size` bytes; all fields little-endian.
// Parsers are pure functions of a byte span (plus the limits and stream format they check
// against), so the connection code, the unit tests and the fuzz targets call the same code.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "knobfusion/core/camera.hpp"
#include "knobfusion/core/frame.hpp"
#include "knobfusion/core/pose.hpp"
#include "knobfusion/server/byte_io.hpp"
#include "knobfusion/server/parse_result.hpp"

namespace kf::server::kfp {

inline constexpr std::array<std::uint8_t, 4> kMagic = {'K', 'F', 'S', 'P'};
inline constexpr std::uint16_t kVersion = 1;
inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::size_t kMaxTokenBytes = 256;
inline constexpr std::size_t kMaxNameBytes = 128;
inline constexpr std::size_t kMaxErrorBytes = 1024;
// Before HELLO the server knows no frame size; a HELLO is small.
inline constexpr std::uint32_t kMaxHelloPayload =
    4 + 16 + 4 + 2 + kMaxTokenBytes + 2 + kMaxNameBytes;

enum class MessageType : std::uint16_t {
  kHello = 1,     // client -> server, first message: camera, reply format, token
  kHelloAck = 2,  // server -> client: accepted, limits
  kFrame = 3,     // client -> server: one depth (+ colour) frame
  kResult = 4,    // server -> client: outcome of one frame, pose, rendered view
  kBye = 5,       // client -> server: end of stream; server answers kBye after the last result
  kError = 6,     // server -> client: why the connection is being closed
  kSave = 7,      // client -> server: write the map now (after the frames sent before it)
  kSaved = 8,     // server -> client: the answer to kSave, same sequence
};
enum class DepthFormat : std::uint8_t { kUint16 = 1, kFloat32 = 2 };
enum class Compression : std::uint8_t { kNone = 0, kZlib = 1 };
enum class ColorFormat : std::uint8_t { kNone = 0, kRgb8 = 1 };
enum class ImageFormat : std::uint8_t { kNone = 0, kRgba8 = 1 };
enum class FrameStatus : std::uint8_t {
  kFused = 0,
  kTrackingFailed = 1,
  kSkipped = 2,  // not fused for another reason (too little valid depth)
  kDropped = 3,  // the server's queue was full: never processed
};

struct Header {
  MessageType type = MessageType::kHello;
  std::uint32_t payload_size = 0;
  std::uint64_t sequence = 0;  // frame counter (kFrame, kResult), else 0
};

// What the server accepts (checked while parsing).
struct Limits {
  int max_width = 1280;
  int max_height = 1024;
  std::uint32_t max_payload_bytes = 16u << 20;
};

struct Hello {
  PinholeIntrinsics K;
  ImageFormat reply_image = ImageFormat::kRgba8;
  Compression reply_compression = Compression::kNone;
  std::string token;
  std::string client_name;
};

struct HelloAck {
  std::uint32_t max_payload_bytes = 0;
  std::uint16_t queue_capacity = 0;
  std::string server_name;
};

struct FrameEncoding {
  DepthFormat depth = DepthFormat::kFloat32;
  Compression depth_compression = Compression::kNone;
  float depth_scale_m = 1.0f;  // metres per unit of kUint16 depth (TUM: 1/5000)
  bool color = false;
  Compression color_compression = Compression::kNone;
};

struct Result {
  FrameStatus status = FrameStatus::kFused;
  bool tracked = false;
  float process_ms = 0;  // pipeline time of the frame
  float queue_ms = 0;    // time the frame waited in the server's queue
  Pose T_W_C = Pose::Identity();
  int width = 0, height = 0;
  ImageFormat image_format = ImageFormat::kNone;
  Bytes image;  // decompressed RGBA8 rows when image_format is kRgba8
};

struct ErrorMessage {
  std::uint16_t code = 0;
  std::string message;
};

// The answer to a SAVE: the file written, or why not (the connection stays open either way).
struct Saved {
  bool ok = false;
  std::uint64_t file_bytes = 0;
  std::uint64_t frames = 0;  // frames fused into the saved map
  std::string detail;        // the server's path of the file, or why it was not written
};

// Error codes of kError.
enum ErrorCode : std::uint16_t {
  kErrorMalformed = 1,
  kErrorTooLarge = 2,
  kErrorOutOfOrder = 3,
  kErrorUnauthorized = 4,
  kErrorBusy = 5,  // another producer holds the session
  kErrorCameraMismatch = 6,
  kErrorTimeout = 7,
  kErrorShutdown = 8,
};

// The largest kFrame payload of a stream with camera K: float depth and RGB colour, both
// uncompressed, or zlib's worst-case expansion of them, plus the fixed fields.
std::uint64_t max_frame_payload(const PinholeIntrinsics& K);

// --- parsing (untrusted input) ---
// `bytes` must be exactly kHeaderSize long. Rejects a wrong magic, version, unknown type,
// non-zero reserved field, or a payload larger than max_payload.
Parsed<Header> parse_header(ByteSpan bytes, std::uint32_t max_payload);
Parsed<Hello> parse_hello(ByteSpan payload, const Limits& limits);
Parsed<HelloAck> parse_hello_ack(ByteSpan payload);
// Decodes one frame of a stream whose camera is K. `sequence` becomes frame.index. Depth that
// is not finite or negative becomes 0 (no reading), as the pipeline's images require.
Parsed<RgbdFrame> parse_frame(ByteSpan payload, const PinholeIntrinsics& K, std::uint64_t sequence,
                              const Limits& limits);
Parsed<Result> parse_result(ByteSpan payload, const Limits& limits);
Parsed<ErrorMessage> parse_error(ByteSpan payload);
Parsed<Saved> parse_saved(ByteSpan payload);
// Frame counters must increase strictly within a connection.
bool sequence_in_order(const std::optional<std::uint64_t>& previous, std::uint64_t next);

// --- encoding (header included) ---
Bytes encode_hello(const Hello& hello);
Bytes encode_hello_ack(const HelloAck& ack);
Bytes encode_frame(const RgbdFrame& frame, std::uint64_t sequence, const FrameEncoding& encoding);
// `image` is RGBA8 rows (width * height * 4 bytes) or empty for no image.
Bytes encode_result(std::uint64_t sequence, const Result& result, ByteSpan image,
                    Compression image_compression);
Bytes encode_error(const ErrorMessage& error);
Bytes encode_bye();
// `request` is the client's number for the request, echoed as the SAVED's sequence.
Bytes encode_save(std::uint64_t request);
Bytes encode_saved(std::uint64_t request, const Saved& saved);

const char* to_string(MessageType type);
const char* to_string(FrameStatus status);

}  // namespace kf::server::kfp
