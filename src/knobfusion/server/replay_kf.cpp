// The replay client over the knobfusion protocol.
#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <thread>

#include "knobfusion/core/error.hpp"
#include "knobfusion/core/timer.hpp"
#include "knobfusion/pipeline/progress.hpp"
#include "knobfusion/server/replay_client.hpp"

namespace kf::server {
namespace {

using namespace kfp;

struct Message {
  Header header;
  Bytes payload;
};

const std::atomic<bool> kNeverStop{false};

Message read_message(const Socket& s, double timeout_s) {
  std::uint8_t head[kHeaderSize];
  IoStatus st = read_exact(s, head, kHeaderSize, kNeverStop, timeout_s);
  if (st != IoStatus::kOk) throw Error(fmt::format("stream: server connection: {}", to_string(st)));
  Parsed<Header> h = parse_header(ByteSpan(head, kHeaderSize), 1u << 30);
  if (!h) throw Error("stream: bad reply from the server: " + h.error());
  Message m{h.value(), Bytes(h->payload_size)};
  st = read_exact(s, m.payload.data(), m.payload.size(), kNeverStop, timeout_s);
  if (st != IoStatus::kOk) throw Error(fmt::format("stream: server connection: {}", to_string(st)));
  if (m.header.type == MessageType::kError) {
    Parsed<ErrorMessage> e = parse_error(m.payload);
    throw Error(fmt::format("stream: server error: {}", e ? e->message : e.error()));
  }
  return m;
}

void send(const Socket& s, const Bytes& message) {
  const IoStatus st = write_all(s, message, 30.0);
  if (st != IoStatus::kOk) throw Error(fmt::format("stream: sending: {}", to_string(st)));
}

class Recorder {
 public:
  Recorder(ReplaySummary& summary, std::size_t first) : summary_(summary), first_(first) {}
  void sent(std::size_t i, double now_ms) {
    const std::lock_guard<std::mutex> lock(mutex_);
    summary_.frames[i - first_].sent_s = now_ms / 1000;
  }
  void loaded(std::size_t i, bool ok, double timestamp_s) {
    const std::lock_guard<std::mutex> lock(mutex_);
    summary_.frames[i - first_].timestamp_s = timestamp_s;
    if (!ok) summary_.frames[i - first_].status = "load_error";
  }
  // Returns false for a result of a frame this client never sent.
  bool result(const Message& m, double now_ms, const Limits& limits) {
    Parsed<Result> r = parse_result(m.payload, limits);
    if (!r) throw Error("stream: bad result: " + r.error());
    const std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t seq = m.header.sequence;
    if (seq < first_ || seq >= first_ + summary_.frames.size()) return false;
    FrameRecord& rec = summary_.frames[seq - first_];
    rec.latency_ms = now_ms - rec.sent_s * 1000;
    rec.status = to_string(r->status);
    rec.image_bytes = r->image.size();
    rec.server_ms = r->process_ms;
    ++summary_.results;
    if (!r->image.empty()) ++summary_.images;
    return true;
  }

 private:
  std::mutex mutex_;
  ReplaySummary& summary_;
  std::size_t first_;
};

}  // namespace

ReplaySummary replay_kf(const Sequence& sequence, const ReplayOptions& o) {
  const PinholeIntrinsics K = sequence.intrinsics();
  const std::size_t first = std::min(o.first, sequence.size());
  const std::size_t end =
      o.frames == 0 ? sequence.size() : std::min(sequence.size(), first + o.frames);
  Socket s = connect_tcp(o.to.host, o.to.port);
  Hello hello{K, o.want_image ? ImageFormat::kRgba8 : ImageFormat::kNone, o.image_compression,
              o.token, o.client_name};
  send(s, encode_hello(hello));
  const Message ack = read_message(s, 10.0);
  if (ack.header.type != MessageType::kHelloAck)
    throw Error(fmt::format("stream: expected HELLO_ACK, got {}", to_string(ack.header.type)));
  Limits limits;
  limits.max_width = limits.max_height = 1 << 15;

  ReplaySummary summary;
  summary.frames.resize(end - first);
  for (std::size_t i = first; i < end; ++i) {
    summary.frames[i - first].index = i;
    summary.frames[i - first].sequence = i;
  }
  Recorder recorder(summary, first);
  ProgressBar progress(end - first, o.progress);
  Stopwatch clock;
  std::string sender_error, receiver_error;
  double first_timestamp_s = 0;
  double base_ms = -1;  // clock time of the first send

  // Loads, paces (real rate) and sends frames; after the last one, BYE.
  auto send_all = [&](bool lockstep) {
    try {
      for (std::size_t i = first; i < end; ++i) {
        RgbdFrame frame;
        try {
          frame = sequence.load(i);
        } catch (const Error& e) {
          recorder.loaded(i, false, 0);
          continue;
        }
        recorder.loaded(i, true, frame.timestamp_s);
        if (o.on_loaded) o.on_loaded(frame);
        if (i == first) first_timestamp_s = frame.timestamp_s;
        const Bytes message = encode_frame(frame, i, o.encoding);
        if (base_ms < 0) base_ms = clock.elapsed_ms();
        if (o.real_rate)
          wait_until_due(clock, base_ms, sequence, first, i, first_timestamp_s, frame.timestamp_s);
        recorder.sent(i, clock.elapsed_ms());
        send(s, message);
        if (lockstep) {
          while (true) {
            const Message m = read_message(s, o.result_timeout_s);
            if (m.header.type == MessageType::kResult &&
                recorder.result(m, clock.elapsed_ms(), limits) && m.header.sequence == i)
              break;
          }
          progress.update(i - first + 1);
        }
      }
      if (o.save_map) send(s, encode_save(1));
      send(s, encode_bye());
    } catch (const Error& e) {
      sender_error = e.what();
      s.shutdown_both();
    }
  };

  // SAVE may take a while on the server (the whole map is written): wait long enough.
  const double last_timeout_s =
      o.save_map ? std::max(o.result_timeout_s, 120.0) : o.result_timeout_s;
  auto keep_saved = [&](const Message& m) {
    if (m.header.type != MessageType::kSaved) return;
    Parsed<Saved> saved = parse_saved(m.payload);
    if (!saved) throw Error("stream: bad SAVED reply: " + saved.error());
    summary.saved = saved.value();
  };
  if (!o.real_rate) {
    send_all(true);
    if (sender_error.empty())
      while (true) {
        const Message m = read_message(s, last_timeout_s);
        if (m.header.type == MessageType::kBye) break;
        keep_saved(m);
      }
  } else {
    std::thread sender([&] { send_all(false); });
    try {
      while (true) {
        const Message m = read_message(s, o.save_map ? last_timeout_s : o.result_timeout_s);
        if (m.header.type == MessageType::kBye) break;
        keep_saved(m);
        if (m.header.type == MessageType::kResult && recorder.result(m, clock.elapsed_ms(), limits))
          progress.update(summary.results);
      }
    } catch (const Error& e) {
      receiver_error = e.what();  // the server's own reason (e.g. shutdown) beats the sender's
      s.shutdown_both();
    }
    sender.join();
  }
  progress.finish();
  summary.error = !receiver_error.empty() ? receiver_error : sender_error;
  summary.wall_s = clock.elapsed_ms() / 1000;
  finish_summary(summary);
  return summary;
}

}  // namespace kf::server
