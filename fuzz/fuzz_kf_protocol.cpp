// libFuzzer target: the knobfusion protocol's parsers on arbitrary bytes. The input is read as
// a conversation (header, payload, header, payload, ...), each payload handed to the parser
// of its type; a HELLO that parses sets the camera later FRAMEs are decoded with.
#include <cstddef>
#include <cstdint>

#include "knobfusion/server/kf_protocol.hpp"

using namespace kf::server;
using namespace kf::server::kfp;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Limits limits;
  limits.max_width = 64;  // keeps decoded frames small so the fuzzer stays fast
  limits.max_height = 64;
  limits.max_payload_bytes = 1 << 20;
  kf::PinholeIntrinsics K{16, 12, 20.f, 20.f, 7.5f, 5.5f};
  ByteSpan rest(data, size);
  while (rest.size() >= kHeaderSize) {
    Parsed<Header> h = parse_header(rest.first(kHeaderSize), limits.max_payload_bytes);
    rest = rest.subspan(kHeaderSize);
    if (!h) break;
    const ByteSpan payload = rest.first(std::min<std::size_t>(h->payload_size, rest.size()));
    rest = rest.subspan(payload.size());
    switch (h->type) {
      case MessageType::kHello:
        if (Parsed<Hello> hello = parse_hello(payload, limits)) K = hello->K;
        break;
      case MessageType::kFrame:
        parse_frame(payload, K, h->sequence, limits);
        break;
      case MessageType::kResult:
        parse_result(payload, limits);
        break;
      case MessageType::kHelloAck:
        parse_hello_ack(payload);
        break;
      case MessageType::kError:
        parse_error(payload);
        break;
      case MessageType::kBye:
        break;
    }
  }
  // Every payload parser also sees the raw input.
  const ByteSpan all(data, size);
  parse_hello(all, limits);
  parse_frame(all, K, 0, limits);
  parse_result(all, limits);
  return 0;
}
