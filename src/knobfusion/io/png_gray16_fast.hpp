#pragma once
// A fast path for the one PNG layout every depth sequence uses: 16-bit grey, not interlaced.
// libpng can only inflate through zlib, which is ~60% of a TUM depth frame's decode; here the
// chunks are walked and CRC-checked, the image data inflated with libdeflate (Adler-32
// checked), and the five PNG row filters undone. Anything else (another layout, an unknown
// critical chunk, a bad CRC, a short or long stream) is declined, and the caller decodes the
// file with libpng, which then decodes it or reports what is wrong in its words.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "knobfusion/core/image.hpp"

namespace kf {

// Decodes `bytes` (a whole PNG file) into `out` (native-endian samples) and returns true, or
// returns false, leaving `out` unspecified, when the file is not one this path handles.
bool decode_png_gray16_fast(const std::vector<unsigned char>& bytes, Image<std::uint16_t>& out);

// Whether a zlib stream of `compressed` bytes can inflate to `raw` bytes (deflate expands at
// most ~1032:1): the fast path declines a header its data cannot fill before allocating it.
bool deflate_can_expand_to(std::size_t compressed, std::size_t raw);

// The same file through libpng alone (what read_png_gray16 falls back to; tests compare the
// two). Throws InputError naming `path` on any failure.
Image<std::uint16_t> decode_png_gray16_with_libpng(const std::string& path,
                                                   const std::vector<unsigned char>& bytes);

}  // namespace kf
