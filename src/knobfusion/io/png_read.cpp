// PNG decoding with libpng. libpng reports errors by longjmp; the functions that call setjmp
// hold no C++ object with a destructor (longjmp over one is undefined behaviour), so every
// libpng call sits in a small C-style step that returns false on error, and the C++ caller
// turns that into an InputError.
#include <fmt/format.h>
#include <png.h>

#include <bit>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

#include "knobfusion/core/error.hpp"
#include "knobfusion/io/file_bytes.hpp"
#include "knobfusion/io/image_io.hpp"
#include "knobfusion/io/png_gray16_fast.hpp"

namespace kf {
namespace {

static_assert(std::endian::native == std::endian::little, "16-bit samples are byte-swapped");

constexpr png_uint_32 kMaxImageSide = 1 << 15;  // guards against absurd allocations

struct PngSource {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  std::size_t offset = 0;
  char message[256] = {};
};

void on_png_error(png_structp png, png_const_charp message) {
  auto* source = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(source->message, sizeof source->message, "%s", message);
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // e.g. ancillary-chunk quirks: harmless

void read_from_memory(png_structp png, png_bytep out, png_size_t count) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  if (source->size - source->offset < count) png_error(png, "file is truncated");
  std::memcpy(out, source->data + source->offset, count);
  source->offset += count;
}

struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0, interlace = 0;
};

bool read_header(png_structp png, png_infop info, PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  png_get_IHDR(png, info, &header->width, &header->height, &header->bit_depth, &header->color_type,
               &header->interlace, nullptr, nullptr);
  return true;
}

bool read_rows(png_structp png, png_infop info, png_bytepp rows, bool swap_16bit) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (swap_16bit) png_set_swap(png);  // PNG stores 16-bit samples big-endian
  if (png_get_interlace_type(png, info) != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

// libpng's read structures; a member of PngReader so that they are freed even when the
// reader's constructor throws.
struct PngReadHandles {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngReadHandles() = default;
  PngReadHandles(const PngReadHandles&) = delete;
  PngReadHandles& operator=(const PngReadHandles&) = delete;
  ~PngReadHandles() { png_destroy_read_struct(&png, &info, nullptr); }
};

// One decode: header on construction, pixels by read_into.
class PngReader {
 public:
  PngReader(const std::string& path, const std::vector<unsigned char>& bytes) : path_(path) {
    if (!has_png_signature(bytes)) throw InputError(path, "not a PNG file (bad signature)");
    source_.data = bytes.data();
    source_.size = bytes.size();
    handles_.png =
        png_create_read_struct(PNG_LIBPNG_VER_STRING, &source_, on_png_error, on_png_warning);
    if (handles_.png != nullptr) handles_.info = png_create_info_struct(handles_.png);
    if (handles_.png == nullptr || handles_.info == nullptr) throw Error("libpng: out of memory");
    png_set_read_fn(handles_.png, &source_, read_from_memory);
    if (!read_header(handles_.png, handles_.info, &header_)) fail();
    if (header_.width > kMaxImageSide || header_.height > kMaxImageSide)
      throw InputError(path,
                       fmt::format("implausible PNG size {}x{}", header_.width, header_.height));
  }
  const PngHeader& header() const { return header_; }

  void require_format(int bit_depth, int color_type, const char* wanted) const {
    if (header_.bit_depth == bit_depth && header_.color_type == color_type) return;
    throw InputError(path_, fmt::format("PNG is {}-bit {}, expected {}", header_.bit_depth,
                                        color_type_name(header_.color_type), wanted));
  }

  template <class T>
  void read_into(Image<T>& image, bool swap_16bit) {
    image.resize(static_cast<int>(header_.width), static_cast<int>(header_.height));
    std::vector<png_bytep> rows(header_.height);
    for (png_uint_32 y = 0; y < header_.height; ++y)
      rows[y] = reinterpret_cast<png_bytep>(&image.at(0, static_cast<int>(y)));
    if (!read_rows(handles_.png, handles_.info, rows.data(), swap_16bit)) fail();
  }

 private:
  [[noreturn]] void fail() const {
    throw InputError(path_, fmt::format("corrupt or truncated PNG ({})", source_.message));
  }
  static const char* color_type_name(int type) {
    switch (type) {
      case PNG_COLOR_TYPE_GRAY:
        return "grey";
      case PNG_COLOR_TYPE_GRAY_ALPHA:
        return "grey+alpha";
      case PNG_COLOR_TYPE_RGB:
        return "RGB";
      case PNG_COLOR_TYPE_RGB_ALPHA:
        return "RGBA";
      case PNG_COLOR_TYPE_PALETTE:
        return "palette";
      default:
        return "unknown colour type";
    }
  }

  std::string path_;
  PngSource source_;
  PngReadHandles handles_;
  PngHeader header_;
};

}  // namespace

Image<std::uint16_t> decode_png_gray16_with_libpng(const std::string& path,
                                                   const std::vector<unsigned char>& bytes) {
  PngReader reader(path, bytes);
  reader.require_format(16, PNG_COLOR_TYPE_GRAY, "16-bit grey (1 channel)");
  Depth16Image image;
  reader.read_into(image, /*swap_16bit=*/true);  // x86 and ARM hosts are little-endian
  return image;
}

Depth16Image read_png_gray16(const std::string& path, const std::optional<ImageSize>& expected) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  Depth16Image image;
  // Other layouts, and every error, go to libpng, which reports them in its words.
  if (!decode_png_gray16_fast(bytes, image)) image = decode_png_gray16_with_libpng(path, bytes);
  check_image_size(path, image.width(), image.height(), expected);
  return image;
}

ColorImage decode_png_rgb8(const std::string& path, const std::vector<unsigned char>& bytes,
                           const std::optional<ImageSize>& expected) {
  static_assert(sizeof(Rgb8) == 3, "rows are decoded straight into Rgb8 pixels");
  PngReader reader(path, bytes);
  reader.require_format(8, PNG_COLOR_TYPE_RGB, "8-bit RGB (3 channels)");
  check_image_size(path, static_cast<int>(reader.header().width),
                   static_cast<int>(reader.header().height), expected);
  ColorImage image;
  reader.read_into(image, /*swap_16bit=*/false);
  return image;
}

ColorImage read_png_rgb8(const std::string& path, const std::optional<ImageSize>& expected) {
  return decode_png_rgb8(path, read_file_bytes(path), expected);
}

}  // namespace kf
