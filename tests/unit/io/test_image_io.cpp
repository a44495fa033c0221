#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <fstream>

#include "io_test_fixtures.hpp"
#include "knobfusion/core/error.hpp"
#include "knobfusion/io/image_io.hpp"

namespace kf {
namespace {

using test::expect_input_error;
using test::TempDir;

// Decodes any PNG to RGBA with libpng's simplified API: an independent check of our writers.
RgbaImage decode_as_rgba(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_file(&image, path.c_str())) << image.message;
  image.format = PNG_FORMAT_RGBA;
  RgbaImage out(static_cast<int>(image.width), static_cast<int>(image.height));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, out.data(), 0, nullptr)) << image.message;
  return out;
}

TEST(ImageIo, Gray16RoundTripKeepsEveryBit) {
  TempDir dir;
  Depth16Image image(5, 3);
  for (std::size_t i = 0; i < image.size(); ++i) image[i] = static_cast<std::uint16_t>(i * 4099);
  image[0] = 0;
  image[1] = 0xffff;
  image[2] = 0x1234;  // byte order: reads back as 0x1234, not 0x3412
  write_png_gray16(dir.file("d.png"), image);
  const Depth16Image back = read_png_gray16(dir.file("d.png"), ImageSize{5, 3});
  ASSERT_EQ(back.width(), 5);
  ASSERT_EQ(back.height(), 3);
  EXPECT_EQ(back.pixels(), image.pixels());
}

TEST(ImageIo, Rgb8PngRoundTripAndSignatureDispatch) {
  TempDir dir;
  const ColorImage image = test::pattern_color(7, 4, 3);
  write_png_rgb8(dir.file("c.png"), image);
  const ColorImage back = read_png_rgb8(dir.file("c.png"));
  ASSERT_EQ(back.size(), image.size());
  for (std::size_t i = 0; i < image.size(); ++i) {
    EXPECT_EQ(back[i].r, image[i].r);
    EXPECT_EQ(back[i].g, image[i].g);
    EXPECT_EQ(back[i].b, image[i].b);
  }
  // A JPEG named .png is still read as JPEG: the signature decides.
  write_jpeg_rgb8(dir.file("really_jpeg.png"), image, 100);
  EXPECT_EQ(read_color_image(dir.file("really_jpeg.png")).width(), 7);
  EXPECT_EQ(read_color_image(dir.file("c.png")).at(6, 3).b, image.at(6, 3).b);
}

TEST(ImageIo, JpegRoundTripIsClose) {
  TempDir dir;
  ColorImage image(32, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x)
      image.at(x, y) = {static_cast<std::uint8_t>(100 + x), static_cast<std::uint8_t>(50 + 2 * y),
                        200};
  write_jpeg_rgb8(dir.file("c.jpg"), image, 100);
  const ColorImage back = read_jpeg_rgb8(dir.file("c.jpg"), ImageSize{32, 16});
  ASSERT_EQ(back.size(), image.size());
  int worst = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    worst = std::max(worst, std::abs(back[i].r - image[i].r));
    worst = std::max(worst, std::abs(back[i].g - image[i].g));
    worst = std::max(worst, std::abs(back[i].b - image[i].b));
  }
  EXPECT_LE(worst, 6);  // quality 100 with 4:2:0 chroma on a smooth ramp
}

TEST(ImageIo, Gray8AndRgbaWritersDecodeIndependently) {
  TempDir dir;
  GrayImage gray(3, 2);
  for (std::size_t i = 0; i < gray.size(); ++i) gray[i] = static_cast<std::uint8_t>(40 * i);
  write_png_gray8(dir.file("g.png"), gray);
  const RgbaImage g = decode_as_rgba(dir.file("g.png"));
  ASSERT_EQ(g.size(), gray.size());
  EXPECT_EQ(g[5].r, 200);
  EXPECT_EQ(g[5].b, 200);
  RgbaImage rgba(2, 2);
  rgba[3] = {1, 2, 3, 128};
  write_png_rgba8(dir.file("a.png"), rgba);
  const RgbaImage a = decode_as_rgba(dir.file("a.png"));
  EXPECT_EQ(a[3].g, 2);
  EXPECT_EQ(a[3].a, 128);
  EXPECT_EQ(a[0].a, 255);
  // Neither is what the strict readers accept.
  expect_input_error([&] { read_png_gray16(dir.file("g.png")); }, {"g.png", "8-bit grey"});
  expect_input_error([&] { read_png_rgb8(dir.file("a.png")); }, {"a.png", "RGBA"});
}

TEST(ImageIo, InMemoryRgbaPngDecodesToTheImageAtEveryLevel) {
  TempDir dir;
  RgbaImage image(5, 3, Rgba8{10, 20, 30, 255});
  image[7] = {200, 100, 50, 7};
  for (int level : {-1, 1, 9}) {
    const std::string png = encode_png_rgba8(image, level);
    ASSERT_GT(png.size(), 33u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    { std::ofstream(dir.file("m.png"), std::ios::binary) << png; }
    const RgbaImage decoded = decode_as_rgba(dir.file("m.png"));
    ASSERT_EQ(decoded.size(), image.size());
    for (std::size_t i = 0; i < image.size(); ++i) {
      EXPECT_EQ(decoded[i].r, image[i].r) << "level " << level << " pixel " << i;
      EXPECT_EQ(decoded[i].a, image[i].a) << "level " << level << " pixel " << i;
    }
  }
  EXPECT_THROW(encode_png_rgba8(RgbaImage()), Error);
}

TEST(ImageIo, MissingFileAndFolder) {
  TempDir dir;
  expect_input_error([&] { read_png_gray16(dir.file("none.png")); }, {"none.png", "not found"});
  expect_input_error([&] { read_color_image(dir.file("none.jpg")); }, {"none.jpg", "not found"});
  expect_input_error([&] { read_png_gray16(dir.path().string()); }, {"is a folder"});
}

TEST(ImageIo, NotAnImage) {
  TempDir dir;
  test::write_text(dir.file("t.png"), "this is text, not a PNG");
  expect_input_error([&] { read_png_gray16(dir.file("t.png")); }, {"t.png", "not a PNG"});
  expect_input_error([&] { read_jpeg_rgb8(dir.file("t.png")); }, {"t.png", "not a JPEG"});
  expect_input_error([&] { read_color_image(dir.file("t.png")); }, {"neither a PNG nor a JPEG"});
  test::write_text(dir.file("empty.png"), "");
  expect_input_error([&] { read_png_gray16(dir.file("empty.png")); }, {"not a PNG"});
}

TEST(ImageIo, TruncatedAndCorruptPngAreErrorsNotCrashes) {
  TempDir dir;
  write_png_gray16(dir.file("d.png"), test::pattern_depth(64, 48, 1));
  const auto bytes = test::file_bytes(dir.file("d.png"));
  for (std::size_t keep : {std::size_t{12}, std::size_t{40}, bytes.size() / 2, bytes.size() - 13}) {
    test::write_bytes(dir.file("cut.png"), {bytes.begin(), bytes.begin() + keep});
    expect_input_error([&] { read_png_gray16(dir.file("cut.png")); },
                       {"cut.png", "corrupt or truncated PNG"});
  }
  auto corrupt = bytes;
  corrupt[bytes.size() / 2] ^= 0x5a;  // inside the image data: CRC / zlib check fails
  test::write_bytes(dir.file("bad.png"), corrupt);
  expect_input_error([&] { read_png_gray16(dir.file("bad.png")); },
                     {"bad.png", "corrupt or truncated PNG"});
}

TEST(ImageIo, TruncatedAndCorruptJpegAreErrorsNotExits) {
  TempDir dir;
  write_jpeg_rgb8(dir.file("c.jpg"), test::pattern_color(64, 48, 2), 90);
  const auto bytes = test::file_bytes(dir.file("c.jpg"));
  for (std::size_t keep : {std::size_t{4}, std::size_t{100}, bytes.size() / 2, bytes.size() - 2}) {
    test::write_bytes(dir.file("cut.jpg"), {bytes.begin(), bytes.begin() + keep});
    expect_input_error([&] { read_jpeg_rgb8(dir.file("cut.jpg")); },
                       {"cut.jpg", "corrupt or truncated JPEG"});
  }
}

TEST(ImageIo, WrongFormatForWhatWasAsked) {
  TempDir dir;
  write_png_rgb8(dir.file("rgb.png"), test::pattern_color(4, 4, 0));
  write_png_gray16(dir.file("d16.png"), test::pattern_depth(4, 4, 0));
  expect_input_error([&] { read_png_gray16(dir.file("rgb.png")); },
                     {"rgb.png", "8-bit RGB", "expected 16-bit grey"});
  expect_input_error([&] { read_png_rgb8(dir.file("d16.png")); },
                     {"d16.png", "16-bit grey", "expected 8-bit RGB"});
  expect_input_error([&] { read_color_image(dir.file("d16.png")); }, {"16-bit grey"});
}

TEST(ImageIo, UnexpectedSize) {
  TempDir dir;
  write_png_gray16(dir.file("d.png"), test::pattern_depth(8, 6, 0));
  write_jpeg_rgb8(dir.file("c.jpg"), test::pattern_color(8, 6, 0));
  expect_input_error(
      [&] {
        read_png_gray16(dir.file("d.png"), ImageSize{640, 480});
      },
      {"d.png", "8x6", "expected 640x480"});
  expect_input_error(
      [&] {
        read_jpeg_rgb8(dir.file("c.jpg"), ImageSize{8, 7});
      },
      {"c.jpg", "8x6", "expected 8x7"});
  EXPECT_NO_THROW(read_png_gray16(dir.file("d.png"), ImageSize{8, 6}));
}

TEST(ImageIo, WritersReportUnwritablePathsAndEmptyImages) {
  TempDir dir;
  const std::string bad = dir.file("no_such_folder/x.png");
  EXPECT_THROW(write_png_gray16(bad, test::pattern_depth(2, 2, 0)), Error);
  EXPECT_THROW(write_png_rgb8(dir.file("e.png"), ColorImage()), Error);
  EXPECT_THROW(write_jpeg_rgb8(bad, test::pattern_color(2, 2, 0)), Error);
  EXPECT_THROW(write_jpeg_rgb8(dir.file("q.jpg"), test::pattern_color(2, 2, 0), 0), Error);
}

}  // namespace
}  // namespace kf
