// The libdeflate fast path for 16-bit grey PNGs against libpng: the same pixels for every row
// filter, size and chunk layout libpng writes; and every file it does not handle, or that is
// damaged, declined so that libpng decodes or reports it.
#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <random>

#include "io_test_fixtures.hpp"
#include "knobfusion/io/png_gray16_fast.hpp"

namespace kf {
namespace {

using test::TempDir;

struct WriteOptions {
  int filters = PNG_ALL_FILTERS;  // png_set_filter's mask: libpng picks per row among them
  int interlace = PNG_INTERLACE_NONE;
  int bit_depth = 16;
  std::size_t idat_bytes = 8192;  // zlib buffer: how large each IDAT chunk is
  bool text_chunks = false;       // a tEXt before and a zTXt after the image data
};

// Writes a grey PNG with libpng (C-style: setjmp holds no C++ object to unwind).
bool write_gray_png(const char* path, const Depth16Image& image, const WriteOptions& o) {
  FILE* file = std::fopen(path, "wb");
  if (file == nullptr) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return false;
  }
  png_init_io(png, file);
  png_set_compression_buffer_size(png, o.idat_bytes);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, o.filters);
  png_set_IHDR(png, info, image.width(), image.height(), o.bit_depth, PNG_COLOR_TYPE_GRAY,
               o.interlace, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_text before{};
  before.compression = PNG_TEXT_COMPRESSION_NONE;
  before.key = const_cast<char*>("Comment");
  before.text = const_cast<char*>("before the image data");
  if (o.text_chunks) png_set_text(png, info, &before, 1);
  png_write_info(png, info);
  if (o.bit_depth == 16) png_set_swap(png);
  const int passes = png_set_interlace_handling(png);
  std::vector<unsigned char> row8(image.width());
  for (int pass = 0; pass < passes; ++pass)
    for (int y = 0; y < image.height(); ++y) {
      const std::uint16_t* row = &image.at(0, y);
      if (o.bit_depth == 16) {
        png_write_row(png, reinterpret_cast<png_const_bytep>(row));
      } else {
        for (int x = 0; x < image.width(); ++x) row8[x] = static_cast<unsigned char>(row[x]);
        png_write_row(png, row8.data());
      }
    }
  png_text after = before;
  after.compression = PNG_TEXT_COMPRESSION_zTXt;
  after.text = const_cast<char*>("after the image data");
  if (o.text_chunks) png_set_text(png, info, &after, 1);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return std::fclose(file) == 0;
}

Depth16Image random_depth(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> sample(0, 0xffff), smooth(-40, 40);
  Depth16Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)  // half noise, half a smooth ramp: both filter paths
      image.at(x, y) = static_cast<std::uint16_t>(
          x < width / 2 ? sample(rng) : 20000 + 37 * x + 11 * y + smooth(rng));
  return image;
}

std::vector<unsigned char> png_bytes(const TempDir& dir, const Depth16Image& image,
                                     const WriteOptions& o) {
  const std::string path = dir.file("t.png");
  EXPECT_TRUE(write_gray_png(path.c_str(), image, o));
  return test::file_bytes(path);
}

TEST(PngGray16Fast, EqualsLibpngForEveryFilterAndSize) {
  TempDir dir;
  const int filters[] = {PNG_FILTER_NONE, PNG_FILTER_SUB,   PNG_FILTER_UP,
                         PNG_FILTER_AVG,  PNG_FILTER_PAETH, PNG_ALL_FILTERS};
  const int sizes[][2] = {{1, 1}, {1, 7}, {3, 2}, {17, 5}, {64, 48}, {640, 4}};
  unsigned seed = 1;
  for (int f : filters)
    for (const auto& wh : sizes) {
      const Depth16Image image = random_depth(wh[0], wh[1], seed++);
      WriteOptions o;
      o.filters = f;
      const auto bytes = png_bytes(dir, image, o);
      Depth16Image fast;
      ASSERT_TRUE(decode_png_gray16_fast(bytes, fast)) << "filter " << f << " " << wh[0];
      EXPECT_EQ(fast.width(), wh[0]);
      EXPECT_EQ(fast.height(), wh[1]);
      EXPECT_EQ(fast.pixels(), image.pixels()) << "filter " << f << " size " << wh[0];
      EXPECT_EQ(decode_png_gray16_with_libpng("t.png", bytes).pixels(), image.pixels());
    }
}

TEST(PngGray16Fast, ManySmallIdatChunksAndAncillaryChunks) {
  TempDir dir;
  const Depth16Image image = random_depth(50, 40, 7);
  WriteOptions o;
  o.idat_bytes = 61;  // dozens of IDATs
  o.text_chunks = true;
  const auto bytes = png_bytes(dir, image, o);
  Depth16Image fast;
  ASSERT_TRUE(decode_png_gray16_fast(bytes, fast));
  EXPECT_EQ(fast.pixels(), image.pixels());
  // read_png_gray16 takes the fast path and returns the same.
  EXPECT_EQ(read_png_gray16(dir.file("t.png")).pixels(), image.pixels());
}

TEST(PngGray16Fast, DeclinesOtherLayoutsWhichLibpngStillReads) {
  TempDir dir;
  const Depth16Image image = random_depth(33, 21, 3);
  WriteOptions interlaced;
  interlaced.interlace = PNG_INTERLACE_ADAM7;
  const auto adam7 = png_bytes(dir, image, interlaced);
  Depth16Image out;
  EXPECT_FALSE(decode_png_gray16_fast(adam7, out));
  EXPECT_EQ(read_png_gray16(dir.file("t.png")).pixels(), image.pixels());  // via libpng

  WriteOptions eight_bit;
  eight_bit.bit_depth = 8;
  EXPECT_FALSE(decode_png_gray16_fast(png_bytes(dir, image, eight_bit), out));
  write_png_rgb8(dir.file("rgb.png"), test::pattern_color(8, 8, 0));
  EXPECT_FALSE(decode_png_gray16_fast(test::file_bytes(dir.file("rgb.png")), out));
  EXPECT_FALSE(decode_png_gray16_fast({}, out));
}

TEST(PngGray16Fast, DeclinesEveryDamagedFile) {
  TempDir dir;
  const Depth16Image image = random_depth(40, 30, 5);
  const auto good = png_bytes(dir, image, WriteOptions{});
  Depth16Image out;
  ASSERT_TRUE(decode_png_gray16_fast(good, out));
  // Every truncation, and a flipped bit at every 7th byte (signature, lengths, types, data,
  // CRCs): declined, never a crash or a wrong image.
  for (std::size_t keep = 0; keep < good.size(); ++keep)
    EXPECT_FALSE(decode_png_gray16_fast({good.begin(), good.begin() + keep}, out)) << keep;
  for (std::size_t at = 0; at < good.size(); at += 7) {
    auto bad = good;
    bad[at] ^= 0x10;
    Depth16Image decoded;
    if (decode_png_gray16_fast(bad, decoded)) {
      ADD_FAILURE() << "byte " << at << " flipped and still decoded";
    }
  }
  // A damaged file reaches libpng, whose error names the file.
  auto bad = good;
  bad[good.size() / 2] ^= 0x5a;
  test::write_bytes(dir.file("bad.png"), bad);
  test::expect_input_error([&] { read_png_gray16(dir.file("bad.png")); },
                           {"bad.png", "corrupt or truncated PNG"});
}

// A header claiming far more pixels than its image data can inflate to (deflate expands at
// most ~1032:1) is declined before the claimed size is allocated.
TEST(PngGray16Fast, DeclinesAHeaderItsDataCannotFill) {
  auto put32 = [](std::vector<unsigned char>& out, std::uint32_t v) {  // big-endian
    for (int i = 3; i >= 0; --i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
  };
  auto chunk = [&](std::vector<unsigned char>& out, const char* type,
                   const std::vector<unsigned char>& body) {
    put32(out, static_cast<std::uint32_t>(body.size()));
    std::vector<unsigned char> typed(type, type + 4);
    typed.insert(typed.end(), body.begin(), body.end());
    out.insert(out.end(), typed.begin(), typed.end());
    put32(out, static_cast<std::uint32_t>(crc32(0, typed.data(), static_cast<uInt>(typed.size()))));
  };
  const std::uint32_t side = 30000;  // 1.8 GB of 16-bit samples
  std::vector<unsigned char> ihdr;
  put32(ihdr, side);
  put32(ihdr, side);
  for (unsigned char b : {16, 0, 0, 0, 0}) ihdr.push_back(b);
  const std::vector<unsigned char> row(2 * side + 1, 0);
  std::vector<unsigned char> idat(compressBound(static_cast<uLong>(row.size())));
  uLongf idat_size = static_cast<uLongf>(idat.size());
  ASSERT_EQ(compress(idat.data(), &idat_size, row.data(), static_cast<uLong>(row.size())), Z_OK);
  idat.resize(idat_size);
  std::vector<unsigned char> png = {137, 80, 78, 71, 13, 10, 26, 10};
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", idat);
  chunk(png, "IEND", {});
  Depth16Image out;
  EXPECT_FALSE(decode_png_gray16_fast(png, out));
  EXPECT_EQ(out.size(), 0u);
  // The rule itself: this file's claim is refused, the densest real stream is not.
  EXPECT_FALSE(deflate_can_expand_to(idat.size(), std::size_t{side} * (2 * side + 1)));
  EXPECT_TRUE(deflate_can_expand_to(idat.size(), row.size()));
  std::vector<unsigned char> zeros(1 << 20, 0), packed(compressBound(1 << 20));
  uLongf packed_size = static_cast<uLongf>(packed.size());
  ASSERT_EQ(compress2(packed.data(), &packed_size, zeros.data(), 1 << 20, 9), Z_OK);
  EXPECT_TRUE(deflate_can_expand_to(packed_size, zeros.size())) << packed_size;
}

}  // namespace
}  // namespace kf
