// PNG encoding with libpng, in memory (then written to a file, or sent to the viewer); same
// setjmp discipline as png_read.cpp.
#include <fmt/format.h>
#include <png.h>

#include <bit>
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/image_io.hpp"

namespace kf {
namespace {

struct PngSink {
  std::string* bytes = nullptr;
  char message[256] = {};
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* sink = static_cast<PngSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", message);
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

void append_bytes(png_structp png, png_bytep data, png_size_t length) {
  static_cast<PngSink*>(png_get_io_ptr(png))
      ->bytes->append(reinterpret_cast<const char*>(data), length);
}

void flush_nothing(png_structp) {}

struct PngLayout {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 8, color_type = PNG_COLOR_TYPE_GRAY;
  int compression_level = -1;  // zlib's: -1 its default, 1 fastest
};

// setjmp lives in this small function with no locals, so nothing is clobbered by longjmp.
bool encode(png_structp png, png_infop info, PngSink* sink, const PngLayout& layout,
            png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, sink, append_bytes, flush_nothing);
  png_set_IHDR(png, info, layout.width, layout.height, layout.bit_depth, layout.color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (layout.compression_level >= 0) png_set_compression_level(png, layout.compression_level);
  png_write_info(png, info);
  if (layout.bit_depth == 16) png_set_swap(png);  // our samples are little-endian
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

// The PNG file of `image` in memory; `what` names it in errors.
template <class T>
std::string encode_png(const std::string& what, const Image<T>& image, int bit_depth,
                       int color_type, int compression_level) {
  static_assert(std::endian::native == std::endian::little, "16-bit samples are byte-swapped");
  if (image.empty()) throw Error(fmt::format("{}: cannot encode an empty image", what));
  std::string bytes;
  PngSink sink;
  sink.bytes = &bytes;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error, on_png_warning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_write_struct(&png, &info);
    throw Error("libpng: out of memory");
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height()));
  for (int y = 0; y < image.height(); ++y)
    rows[static_cast<std::size_t>(y)] =
        const_cast<png_bytep>(reinterpret_cast<const png_byte*>(&image.at(0, y)));
  const PngLayout layout{static_cast<png_uint_32>(image.width()),
                         static_cast<png_uint_32>(image.height()), bit_depth, color_type,
                         compression_level};
  const bool ok = encode(png, info, &sink, layout, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) throw Error(fmt::format("{}: PNG encoding failed ({})", what, sink.message));
  return bytes;
}

template <class T>
void write_png(const std::string& path, const Image<T>& image, int bit_depth, int color_type) {
  const std::string bytes = encode_png(path, image, bit_depth, color_type, -1);
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) throw Error(fmt::format("{}: cannot open for writing", path));
  if (std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size() ||
      std::fflush(file.get()) != 0 || std::ferror(file.get()))
    throw Error(fmt::format("{}: write error", path));
}

}  // namespace

void write_png_gray16(const std::string& path, const Depth16Image& image) {
  write_png(path, image, 16, PNG_COLOR_TYPE_GRAY);
}

void write_png_gray8(const std::string& path, const GrayImage& image) {
  write_png(path, image, 8, PNG_COLOR_TYPE_GRAY);
}

void write_png_rgb8(const std::string& path, const ColorImage& image) {
  static_assert(sizeof(Rgb8) == 3);
  write_png(path, image, 8, PNG_COLOR_TYPE_RGB);
}

void write_png_rgba8(const std::string& path, const RgbaImage& image) {
  static_assert(sizeof(Rgba8) == 4);
  write_png(path, image, 8, PNG_COLOR_TYPE_RGB_ALPHA);
}

std::string encode_png_rgba8(const RgbaImage& image, int compression_level) {
  return encode_png("in-memory RGBA image", image, 8, PNG_COLOR_TYPE_RGB_ALPHA, compression_level);
}

}  // namespace kf
