// One knobfusion-protocol producer: HELLO, then FRAMEs answered by RESULTs, then BYE.
#include <fmt/format.h>

#include <atomic>
#include <limits>
#include <thread>
#include <variant>

#include "knobfusion/server/connections.hpp"
#include "knobfusion/server/kf_outbox.hpp"
#include "knobfusion/server/log.hpp"

namespace kf::server {
namespace {

using namespace kfp;

// A reason to close the connection, and what to tell the client.
struct Failure {
  std::uint16_t code = 0;
  std::string reason;
};

struct Message {
  Header header;
  Bytes payload;
};

// Reads one whole message; a Failure (code 0: the client just left) when it cannot.
std::variant<Message, Failure> read_message(const Socket& s, ServerContext& ctx,
                                            std::uint32_t max_payload, double timeout_s) {
  std::uint8_t head[kHeaderSize];
  const IoStatus st = read_exact(s, head, kHeaderSize, ctx.stopping, timeout_s);
  if (st == IoStatus::kClosed || st == IoStatus::kStopped) return Failure{0, to_string(st)};
  if (st != IoStatus::kOk)
    return Failure{st == IoStatus::kTimeout ? kErrorTimeout : kErrorMalformed,
                   fmt::format("reading a header: {}", to_string(st))};
  Parsed<Header> header = parse_header(ByteSpan(head, kHeaderSize), max_payload);
  if (!header)
    return Failure{
        header.error().find("exceeds") != std::string::npos ? kErrorTooLarge : kErrorMalformed,
        header.error()};
  Message m{header.value(), Bytes(header->payload_size)};
  const IoStatus body = read_exact(s, m.payload.data(), m.payload.size(), ctx.stopping, timeout_s);
  if (body == IoStatus::kStopped) return Failure{0, to_string(body)};
  if (body != IoStatus::kOk)
    return Failure{
        kErrorMalformed,
        fmt::format("{} payload of {} bytes: {}", to_string(m.header.type), m.payload.size(),
                    to_string(body == IoStatus::kClosed ? IoStatus::kTruncated : body))};
  return m;
}

void send_error_now(const Socket& s, const Failure& f, double timeout_s) {
  write_all(s, encode_error({f.code, f.reason}), timeout_s);
}

// What the writer thread reports to its connection (failure is read after the join).
struct WriterState {
  std::atomic<bool> done{false};
  std::atomic<bool> give_up{false};  // set by the connection when the last replies time out
  std::string failure;
};

Bytes encode_reply(const ProcessedFrame& f, const Hello& hello) {
  Result r;
  r.status = f.dropped                            ? FrameStatus::kDropped
             : f.result.fused                     ? FrameStatus::kFused
             : !f.result.tracking.failure.empty() ? FrameStatus::kTrackingFailed
                                                  : FrameStatus::kSkipped;
  r.tracked = f.result.tracked;
  r.process_ms = static_cast<float>(f.process_ms);
  r.queue_ms = static_cast<float>(f.queue_ms);
  r.T_W_C = f.result.T_W_C;
  const bool send_image = f.image && hello.reply_image == ImageFormat::kRgba8;
  ByteSpan image;
  if (send_image) {
    r.width = f.image->width(), r.height = f.image->height();
    image = ByteSpan(reinterpret_cast<const std::uint8_t*>(f.image->data()), f.image->size() * 4);
  }
  return encode_result(f.sequence, r, image, hello.reply_compression);
}

// Encodes and sends replies until the outbox closes. While the producer is connected a write
// waits as long as the client takes to read (the outbox drops results meanwhile, so the
// producer's frames are never held up); a failed write shuts the socket down so the reader
// wakes up.
void writer_loop(const Socket& s, KfOutbox& outbox, const Hello& hello, WriterState& state) {
  constexpr double kWaitForever = std::numeric_limits<double>::infinity();
  while (std::optional<KfOutbox::Item> item = outbox.next()) {
    const Bytes message = item->frame ? encode_reply(*item->frame, hello) : std::move(item->raw);
    const IoStatus st = write_all(s, message, kWaitForever, &state.give_up);
    if (st != IoStatus::kOk) {
      state.failure = st == IoStatus::kStopped ? "client did not read its last replies"
                                               : fmt::format("sending a reply: {}", to_string(st));
      s.shutdown_both();
      break;
    }
  }
  state.done = true;
}

Saved save_map_for(ServerContext& ctx) {
  try {
    const SavedMap saved = ctx.session.save_map();
    return {true, saved.file_bytes, saved.frames, saved.path};
  } catch (const std::exception& e) {
    return {false, 0, 0, e.what()};
  }
}

// Waits until the worker has answered every frame this connection submitted (processed or
// dropped: the outbox takes them without blocking, so this always ends).
void wait_answered(const KfOutbox& outbox, std::size_t submitted) {
  while (outbox.delivered() < submitted) std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

}  // namespace

void serve_kf_connection(Socket socket, ServerContext& ctx) {
  const std::string peer = peer_address(socket);
  auto first = read_message(socket, ctx, kMaxHelloPayload, ctx.options.hello_timeout_s);
  if (auto* f = std::get_if<Failure>(&first)) {
    if (f->code != 0) send_error_now(socket, *f, 1.0);
    ctx.client_dropped(peer, f->code != 0 ? f->reason : "left before HELLO");
    return;
  }
  const Message& hello_message = std::get<Message>(first);
  if (hello_message.header.type != MessageType::kHello) {
    const Failure f{kErrorMalformed,
                    fmt::format("expected HELLO, got {}", to_string(hello_message.header.type))};
    send_error_now(socket, f, 1.0);
    return ctx.client_dropped(peer, f.reason);
  }
  Parsed<Hello> hello = parse_hello(hello_message.payload, ctx.options.limits);
  Failure refused;
  if (!hello) {
    refused = {kErrorMalformed, hello.error()};
  } else if (!ctx.token_ok(hello->token)) {
    refused = {kErrorUnauthorized, "wrong or missing token"};
  } else if (auto why = ctx.session.acquire_producer(hello->K, "kf " + peer)) {
    refused = {why->find("camera") != std::string::npos ? kErrorCameraMismatch : kErrorBusy, *why};
  }
  if (!refused.reason.empty()) {
    send_error_now(socket, refused, 1.0);
    return ctx.client_dropped(peer, refused.reason);
  }
  if (const int bytes = ctx.options.reply_send_buffer_bytes; bytes > 0)
    if (const std::string why = set_send_buffer(socket, bytes); !why.empty())
      log_event("{}: cannot set the send buffer to {} bytes ({})", peer, bytes, why);
  const PinholeIntrinsics K = hello->K;
  const auto max_payload = static_cast<std::uint32_t>(max_frame_payload(K));
  write_all(socket,
            encode_hello_ack({max_payload,
                              static_cast<std::uint16_t>(ctx.session.options().queue_capacity),
                              "knobfusion 0.1.0"}),
            ctx.options.write_timeout_s);
  log_event("{}: producer '{}' connected, camera {}", peer, hello->client_name, K.to_string());

  auto outbox = std::make_shared<KfOutbox>();
  WriterState writer_state;
  std::thread writer([&] { writer_loop(socket, *outbox, hello.value(), writer_state); });
  std::optional<std::uint64_t> last_sequence;
  std::size_t submitted = 0;
  Failure failure;
  bool bye = false;
  while (!bye) {
    auto next = read_message(socket, ctx, max_payload, ctx.options.client_timeout_s);
    if (auto* f = std::get_if<Failure>(&next)) {
      failure = *f;
      if (f->code == 0 && !ctx.stopping) failure.reason = "disconnected without BYE";
      break;
    }
    Message& m = std::get<Message>(next);
    if (m.header.type == MessageType::kBye) {
      bye = true;
    } else if (m.header.type == MessageType::kSave) {
      wait_answered(*outbox, submitted);  // the map holds every frame sent before the SAVE
      outbox->push_raw(encode_saved(m.header.sequence, save_map_for(ctx)));
    } else if (m.header.type != MessageType::kFrame) {
      failure = {kErrorMalformed, fmt::format("unexpected {} message", to_string(m.header.type))};
      break;
    } else if (!sequence_in_order(last_sequence, m.header.sequence)) {
      failure = {kErrorOutOfOrder,
                 fmt::format("frame counter {} after {}", m.header.sequence, *last_sequence)};
      break;
    } else {
      Parsed<RgbdFrame> frame = parse_frame(m.payload, K, m.header.sequence, ctx.options.limits);
      if (!frame) {
        failure = {kErrorMalformed, frame.error()};
        break;
      }
      if (!ctx.session.claim_timestamp(frame->timestamp_s)) {
        failure = {kErrorOutOfOrder,
                   fmt::format("frame {}: timestamp {:.6f} is not after the session's last frame",
                               m.header.sequence, frame->timestamp_s)};
        break;
      }
      last_sequence = m.header.sequence;
      ctx.session.submit({std::move(frame.value()), m.header.sequence, Clock::now(), outbox});
      ++submitted;
    }
  }
  // Every frame this client sent is answered before the connection closes (nothing lost).
  wait_answered(*outbox, submitted);
  if (bye) outbox->push_raw(encode_bye());
  if (failure.code != 0) outbox->push_raw(encode_error({failure.code, failure.reason}));
  if (ctx.stopping && !bye) outbox->push_raw(encode_error({kErrorShutdown, "server stopping"}));
  outbox->close();
  // The last replies get write_timeout_s to go out; a client not reading by then is cut off.
  const auto deadline = Clock::now() + std::chrono::duration<double>(ctx.options.write_timeout_s);
  while (!writer_state.done && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  writer_state.give_up = true;
  writer.join();
  ctx.results_dropped(outbox->results_dropped());
  ctx.session.release_producer();
  if (outbox->results_dropped() > 0)
    log_event("{}: {} of {} results dropped unsent (the client did not read them in time)", peer,
              outbox->results_dropped(), submitted);
  const std::string& write_failure = writer_state.failure;
  const std::string reason = !write_failure.empty() ? write_failure : failure.reason;
  if (failure.code != 0 || !write_failure.empty() || (!bye && !ctx.stopping)) {
    ctx.client_dropped(peer, fmt::format("{} (after {} frames)", reason, submitted));
  } else {
    log_event("{}: producer finished after {} frames{}", peer, submitted,
              bye ? "" : " (server stopping)");
  }
}

}  // namespace kf::server
