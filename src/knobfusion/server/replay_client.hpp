#pragma once
// `knobfusion stream`: replays a recorded sequence to a server, at the sequence's own frame
// rate or as fast as the server answers, in the knobfusion or the tablet protocol, and records
// the round-trip latency of every frame (send to result; tablet: send to the last of the ack
// and the complete UDP image).
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "knobfusion/core/sequence.hpp"
#include "knobfusion/core/timer.hpp"
#include "knobfusion/server/kf_protocol.hpp"
#include "knobfusion/server/socket.hpp"

namespace kf::server {

enum class StreamProtocol { kKf, kTablet };

struct ReplayOptions {
  Endpoint to;
  StreamProtocol protocol = StreamProtocol::kKf;
  bool real_rate = false;  // false: next frame as soon as the previous one is answered
  std::size_t first = 0;
  std::size_t frames = 0;  // 0 = all
  kfp::FrameEncoding encoding;
  bool want_image = true;
  kfp::Compression image_compression = kfp::Compression::kNone;
  std::string token;
  std::string client_name = "knobfusion stream";
  std::uint16_t udp_port = 4531;  // tablet: where this client receives the images (0: ignore them)
  double result_timeout_s = 30;
  std::string depth_folder;  // tablet: also write the depth maps the server will see
  bool save_map = false;     // kf: ask the server to save its map after the last frame
  std::function<void(const RgbdFrame&)> on_loaded;  // each frame before it is sent
  bool progress = true;
};

struct FrameRecord {
  std::size_t index = 0;
  std::uint64_t sequence = 0;
  double timestamp_s = 0;
  double sent_s = 0;  // since the first send
  double latency_ms = std::numeric_limits<double>::quiet_NaN();
  std::string status = "lost";  // server's frame status, "acked", or "lost"
  std::size_t image_bytes = 0;
  double server_ms = std::numeric_limits<double>::quiet_NaN();  // pipeline time reported back
};

struct ReplaySummary {
  std::vector<FrameRecord> frames;
  std::size_t results = 0;
  std::size_t images = 0;
  double wall_s = 0;
  double median_ms = 0, p95_ms = 0;  // over the frames that were answered
  std::string error;  // why the stream ended early (server error, connection lost), or empty
  std::optional<kfp::Saved> saved;  // the server's answer to save_map
};

// Throw kf::Error when the server cannot be reached or refuses the stream; a stream that ends
// early later on (server stopping, connection lost) returns what was answered, with `error`.
ReplaySummary replay_kf(const Sequence& sequence, const ReplayOptions& options);
ReplaySummary replay_tablet(const Sequence& sequence, const ReplayOptions& options);

void finish_summary(ReplaySummary& summary);
void write_latency_csv(const std::string& path, const ReplaySummary& summary);

// Frame i's send time relative to the first frame: its timestamp offset when increasing,
// else i times the sequence's nominal period.
double replay_offset_s(const Sequence& sequence, std::size_t first, std::size_t i,
                       double first_timestamp_s, double timestamp_s);

// At the real rate: sleeps until frame i is due (base_ms on `clock` plus its replay offset).
void wait_until_due(const Stopwatch& clock, double base_ms, const Sequence& sequence,
                    std::size_t first, std::size_t i, double first_timestamp_s, double timestamp_s);

}  // namespace kf::server
