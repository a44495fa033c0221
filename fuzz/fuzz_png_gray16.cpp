// libFuzzer target: the libdeflate fast path for 16-bit grey PNGs (io/png_gray16_fast) on
// arbitrary bytes. It parses chunks and undoes row filters by hand, so it must decline what it
// cannot decode and never read or write out of bounds; a decoded image has the size its header
// gives. Each chunk's CRC is set right before decoding (else nearly every mutation would be
// declined at the first CRC and the fuzzer would never reach inflate).
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "knobfusion/io/png_gray16_fast.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<unsigned char> bytes(data, data + size);
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t{bytes[at]} << 24) | (std::uint32_t{bytes[at + 1]} << 16) |
           (std::uint32_t{bytes[at + 2]} << 8) | bytes[at + 3];
  };
  for (std::size_t at = 8; at + 12 <= size;) {
    const std::uint32_t length = be32(at);
    if (length > size - at - 12) break;
    const std::uint32_t crc =
        static_cast<std::uint32_t>(crc32(0, bytes.data() + at + 4, length + 4));
    for (int i = 0; i < 4; ++i)
      bytes[at + 8 + length + i] = static_cast<unsigned char>(crc >> (24 - 8 * i));
    at += 12 + length;
  }
  kf::Image<std::uint16_t> image;
  if (kf::decode_png_gray16_fast(bytes, image)) {
    // IHDR follows the signature and its length: width and height at bytes 16 and 20.
    if (static_cast<std::uint32_t>(image.width()) != be32(16) ||
        static_cast<std::uint32_t>(image.height()) != be32(20))
      std::abort();
  }
  return 0;
}
