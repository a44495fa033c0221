#pragma once
// PNG (libpng) and JPEG (libjpeg-turbo) image files. Readers are strict: the file must hold
// exactly the pixel format asked for (a 16-bit depth PNG is never silently read from an 8-bit
// file), and every failure (missing, not an image, truncated, corrupt, wrong format or size)
// is an InputError naming the file. libpng and libjpeg errors never crash or exit.
#include <cstdint>
#include <optional>
#include <string>

#include "knobfusion/core/image.hpp"

namespace kf {

using Depth16Image = Image<std::uint16_t>;  // raw sensor units (TUM: 5000 per metre)

struct ImageSize {
  int width = 0;
  int height = 0;
};

// 16-bit single-channel PNG (TUM / ICL-NUIM depth). `expected` rejects other sizes.
Depth16Image read_png_gray16(const std::string& path,
                             const std::optional<ImageSize>& expected = std::nullopt);
// 8-bit RGB PNG (no alpha, no palette).
ColorImage read_png_rgb8(const std::string& path,
                         const std::optional<ImageSize>& expected = std::nullopt);
// 3-channel (YCbCr or RGB) baseline or progressive JPEG. A truncated or corrupt stream, which
// libjpeg would only warn about and pad with grey, is an error.
ColorImage read_jpeg_rgb8(const std::string& path,
                          const std::optional<ImageSize>& expected = std::nullopt);
// PNG or JPEG chosen by the file's signature bytes (not its extension).
ColorImage read_color_image(const std::string& path,
                            const std::optional<ImageSize>& expected = std::nullopt);

// Writers throw kf::Error naming the file when it cannot be written or the image is empty.
void write_png_gray16(const std::string& path, const Depth16Image& image);
void write_png_gray8(const std::string& path, const GrayImage& image);
void write_png_rgb8(const std::string& path, const ColorImage& image);
void write_png_rgba8(const std::string& path, const RgbaImage& image);
// The bytes of an RGBA8 PNG file; compression_level is zlib's (1 fastest, 9 smallest, -1 its
// default). Throws kf::Error for an empty image.
std::string encode_png_rgba8(const RgbaImage& image, int compression_level = -1);
// Baseline JPEG, quality 1..100 (fixtures and synthetic colour; lossy).
void write_jpeg_rgb8(const std::string& path, const ColorImage& image, int quality = 90);

}  // namespace kf
