#include "knobfusion/io/png_gray16_fast.hpp"

#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>

namespace kf {
namespace {

constexpr unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
constexpr std::uint32_t kMaxSide = 1 << 15;  // as the libpng reader's guard
constexpr int kBytesPerPixel = 2;            // 16-bit grey

std::uint32_t big_endian_u32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// Per thread: the decompressor and the buffers, reused from frame to frame.
struct Scratch {
  std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> inflater{
      libdeflate_alloc_decompressor()};
  std::vector<unsigned char> compressed, filtered;
};

Scratch& thread_scratch() {
  thread_local Scratch scratch;
  return scratch;
}

// The chunk walk: IHDR first, IDATs in one run, ancillary chunks skipped, IEND last; every
// CRC checked. Leaves the concatenated IDAT payload in `compressed`.
bool read_chunks(const std::vector<unsigned char>& bytes, std::uint32_t* width,
                 std::uint32_t* height, std::vector<unsigned char>& compressed) {
  if (bytes.size() < sizeof kSignature ||
      std::memcmp(bytes.data(), kSignature, sizeof kSignature) != 0)
    return false;
  compressed.clear();
  std::size_t at = sizeof kSignature;
  bool header = false, idat_done = false;
  while (true) {
    if (bytes.size() - at < 12) return false;  // no room for length, type and CRC
    const unsigned char* chunk = bytes.data() + at;
    const std::uint32_t length = big_endian_u32(chunk);
    if (length > 0x7fffffffu || bytes.size() - at - 12 < length) return false;
    const unsigned char* type = chunk + 4;
    const unsigned char* data = chunk + 8;
    if (libdeflate_crc32(0, type, length + 4) != big_endian_u32(data + length)) return false;
    at += 12 + static_cast<std::size_t>(length);
    const bool is_idat = std::memcmp(type, "IDAT", 4) == 0;
    if (!header) {
      // IHDR: width, height, bit depth 16, colour type 0 (grey), compression, filter and
      // interlace methods 0.
      if (std::memcmp(type, "IHDR", 4) != 0 || length != 13) return false;
      *width = big_endian_u32(data);
      *height = big_endian_u32(data + 4);
      if (*width == 0 || *height == 0 || *width > kMaxSide || *height > kMaxSide) return false;
      if (data[8] != 16 || data[9] != 0 || data[10] != 0 || data[11] != 0 || data[12] != 0)
        return false;
      header = true;
    } else if (is_idat) {
      if (idat_done) return false;  // IDATs must be consecutive
      compressed.insert(compressed.end(), data, data + length);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      return !compressed.empty();
    } else if ((type[0] & 0x20) == 0) {
      return false;  // a critical chunk this path does not know (e.g. PLTE)
    }
    if (!is_idat && !compressed.empty()) idat_done = true;
  }
}

// Paeth predictor (PNG spec, section 9.4).
unsigned char paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<unsigned char>(a);
  return static_cast<unsigned char>(pb <= pc ? b : c);
}

// Undoes one row's filter in place; `prev` is the unfiltered row above (zeros for the first).
bool unfilter_row(int filter, unsigned char* row, const unsigned char* prev, std::size_t n) {
  constexpr std::size_t bpp = kBytesPerPixel;
  switch (filter) {
    case 0:  // None
      return true;
    case 1:  // Sub
      for (std::size_t i = bpp; i < n; ++i)
        row[i] = static_cast<unsigned char>(row[i] + row[i - bpp]);
      return true;
    case 2:  // Up
      for (std::size_t i = 0; i < n; ++i) row[i] = static_cast<unsigned char>(row[i] + prev[i]);
      return true;
    case 3:  // Average
      for (std::size_t i = 0; i < n; ++i) {
        const int left = i >= bpp ? row[i - bpp] : 0;
        row[i] = static_cast<unsigned char>(row[i] + ((left + prev[i]) >> 1));
      }
      return true;
    case 4:  // Paeth
      for (std::size_t i = 0; i < n; ++i) {
        const int left = i >= bpp ? row[i - bpp] : 0, up_left = i >= bpp ? prev[i - bpp] : 0;
        row[i] = static_cast<unsigned char>(row[i] + paeth(left, prev[i], up_left));
      }
      return true;
    default:
      return false;
  }
}

}  // namespace

bool deflate_can_expand_to(std::size_t compressed, std::size_t raw) {
  // 258 bytes per (at least 2-bit) length/distance code, plus the stream's own overhead.
  return raw <= compressed * 1032 + 1024;
}

bool decode_png_gray16_fast(const std::vector<unsigned char>& bytes, Image<std::uint16_t>& out) {
  Scratch& s = thread_scratch();
  if (!s.inflater) return false;
  std::uint32_t width = 0, height = 0;
  if (!read_chunks(bytes, &width, &height, s.compressed)) return false;
  const std::size_t row_bytes = static_cast<std::size_t>(width) * kBytesPerPixel;
  const std::size_t stride = row_bytes + 1;  // each row starts with its filter type
  if (!deflate_can_expand_to(s.compressed.size(), stride * height)) return false;
  s.filtered.resize(stride * height);
  // Exactly this many bytes or the stream is declined (no actual-size pointer given).
  if (libdeflate_zlib_decompress(s.inflater.get(), s.compressed.data(), s.compressed.size(),
                                 s.filtered.data(), s.filtered.size(),
                                 nullptr) != LIBDEFLATE_SUCCESS)
    return false;
  const std::vector<unsigned char> zero_row(row_bytes, 0);
  out.resize(static_cast<int>(width), static_cast<int>(height));
  for (std::uint32_t y = 0; y < height; ++y) {
    unsigned char* row = s.filtered.data() + y * stride;
    const unsigned char* prev = y == 0 ? zero_row.data() : row - stride + 1;
    if (!unfilter_row(row[0], row + 1, prev, row_bytes)) return false;
    std::uint16_t* dst = &out.at(0, static_cast<int>(y));
    for (std::uint32_t x = 0; x < width; ++x)  // PNG samples are big-endian
      dst[x] = static_cast<std::uint16_t>((row[1 + 2 * x] << 8) | row[2 + 2 * x]);
  }
  return true;
}

}  // namespace kf
