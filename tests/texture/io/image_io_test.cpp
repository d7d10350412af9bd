#include "texture/io/image_io.h"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "seams/mesh/errors.h"
#include "tests/support/temp_dir.h"

namespace {


// Random image whose values are exact multiples of 1/levels (so quantization is lossless).
io::Image random_image(int w, int h, int c, int levels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> U(0, levels);
  io::Image img(w, h, c);
  for (float& v : img.pixels) v = static_cast<float>(U(rng)) / static_cast<float>(levels);
  return img;
}

std::vector<std::uint8_t> file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

TEST(ImageIo, Png8RoundTripIsExactIncludingStraightAlpha) {
  const test_support::TempDir dir("texflat_image_io_test_");
  for (int c = 1; c <= 4; ++c) {
    io::Image img = random_image(37, 23, c, 255, c);
    if (c == 4) img.at(3, 4, 3) = 0.0f;  // colour under zero alpha must survive (no premultiply)
    const auto path = dir / ("rt8_" + std::to_string(c) + ".png");
    io::write_image(path.string(), img);
    const io::Image back = io::read_image(path.string());
    ASSERT_EQ(back.width, 37);
    ASSERT_EQ(back.height, 23);
    ASSERT_EQ(back.channels, c);
    for (size_t i = 0; i < img.pixels.size(); ++i) ASSERT_FLOAT_EQ(back.pixels[i], img.pixels[i]) << i;
  }
}

// A palette PNG: the image's own colours come back exactly, in one byte a texel, and the
// file names the palette; blends far from every colour keep one value per channel instead.
TEST(ImageIo, PalettePngKeepsItsColoursAndRefusesBlends) {
  std::mt19937 rng(7);
  std::vector<io::Rgba8> palette;
  for (int k = 0; k < 40; ++k)
    palette.push_back({static_cast<std::uint8_t>(rng() % 256), static_cast<std::uint8_t>(rng() % 256),
                       static_cast<std::uint8_t>(rng() % 256), static_cast<std::uint8_t>(k % 5 == 0 ? 128 : 255)});
  io::Image img(256, 192, 4);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 4; ++c) img.at(x, y, c) = palette[(x / 8 + y / 6) % palette.size()][c] / 255.0f;
  io::WriteImageOptions options;
  options.palette = palette;
  const std::vector<std::uint8_t> indexed = io::encode_image(img, options);
  const std::vector<std::uint8_t> plain = io::encode_image(img);
  EXPECT_EQ(indexed[25], 3);  // IHDR colour type: palette
  EXPECT_EQ(io::png_palette(indexed), palette);
  EXPECT_TRUE(io::png_palette(plain).empty());
  EXPECT_LT(indexed.size(), plain.size());
  const io::Image back = io::decode_image(indexed);
  ASSERT_EQ(back.channels, 4);
  for (size_t i = 0; i < img.pixels.size(); ++i) ASSERT_FLOAT_EQ(back.pixels[i], img.pixels[i]) << i;

  // A grey ramp against a black-and-white palette: RMS 73 levels, far above max_palette_error.
  io::Image ramp(256, 4, 3);
  for (int y = 0; y < ramp.height; ++y)
    for (int x = 0; x < ramp.width; ++x)
      for (int c = 0; c < 3; ++c) ramp.at(x, y, c) = x / 255.0f;
  options.palette = {{0, 0, 0, 255}, {255, 255, 255, 255}};
  const std::vector<std::uint8_t> refused = io::encode_image(ramp, options);
  EXPECT_TRUE(io::png_palette(refused).empty());
  EXPECT_EQ(refused, io::encode_image(ramp));
  options.max_palette_error = 80;
  EXPECT_EQ(io::png_palette(io::encode_image(ramp, options)), options.palette);
  options.palette.assign(257, {0, 0, 0, 255});
  EXPECT_THROW(io::encode_image(ramp, options), mesh::InvalidInput);
}

TEST(ImageIo, Png16RoundTripIsExact) {
  const test_support::TempDir dir("texflat_image_io_test_");
  const io::Image img = random_image(19, 31, 3, 65535, 5);
  io::WriteImageOptions opt;
  opt.bits = 16;
  opt.srgb = false;
  const auto path = dir / "rt16.png";
  io::write_image(path.string(), img, opt);
  const io::Image back = io::read_image(path.string());
  ASSERT_EQ(back.pixels.size(), img.pixels.size());
  double worst = 0.0;
  for (size_t i = 0; i < img.pixels.size(); ++i) worst = std::max(worst, double(std::abs(back.pixels[i] - img.pixels[i])));
  EXPECT_LT(worst, 0.5 / 65535.0);
}

TEST(ImageIo, PngOfManyRowBlocksRoundTripsAndIsDeterministic) {
  // Taller than several of the encoder's parallel row blocks, with a partial last block.
  const test_support::TempDir dir("texflat_image_io_test_");
  for (int bits : {8, 16}) {
    const io::Image img = random_image(45, 301, 3, bits == 8 ? 255 : 65535, 11);
    io::WriteImageOptions opt;
    opt.bits = bits;
    const std::vector<std::uint8_t> a = io::encode_image(img, opt);
    EXPECT_EQ(a, io::encode_image(img, opt));
    const auto path = dir / ("blocks" + std::to_string(bits) + ".png");
    io::write_image(path.string(), img, opt);
    const io::Image back = io::read_image(path.string());
    ASSERT_EQ(back.height, 301);
    double worst = 0.0;
    for (size_t i = 0; i < img.pixels.size(); ++i) worst = std::max(worst, double(std::abs(back.pixels[i] - img.pixels[i])));
    EXPECT_LT(worst, 0.5 / (bits == 8 ? 255.0 : 65535.0));
  }
}

TEST(ImageIo, QuantizationRoundsAndClamps) {
  io::Image img(4, 1, 1);
  img.pixels = {-0.5f, 0.5f / 255.0f + 1e-4f, 2.0f, 100.4f / 255.0f};
  const test_support::TempDir dir("texflat_image_io_test_");
  const auto path = dir / "q.png";
  io::write_image(path.string(), img);
  const io::Image back = io::read_image(path.string());
  EXPECT_FLOAT_EQ(back.pixels[0], 0.0f);
  EXPECT_FLOAT_EQ(back.pixels[1], 1.0f / 255.0f);
  EXPECT_FLOAT_EQ(back.pixels[2], 1.0f);
  EXPECT_FLOAT_EQ(back.pixels[3], 100.0f / 255.0f);
}

TEST(ImageIo, JpegOfASmoothImageIsClose) {
  io::Image img(64, 48, 4);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      img.at(x, y, 0) = 0.5f + 0.4f * std::sin(x * 0.1f);
      img.at(x, y, 1) = 0.5f + 0.4f * std::cos(y * 0.13f);
      img.at(x, y, 2) = (x + y) / 112.0f;
      img.at(x, y, 3) = 1.0f;
    }
  }
  const test_support::TempDir dir("texflat_image_io_test_");
  const auto path = dir / "smooth.JPG";
  io::write_image(path.string(), img);
  const io::Image back = io::read_image(path.string());
  ASSERT_EQ(back.channels, 3);  // alpha dropped
  double se = 0.0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      for (int c = 0; c < 3; ++c) se += std::pow(back.at(x, y, c) - img.at(x, y, c), 2);
    }
  }
  const double psnr = 10 * std::log10(1.0 / (se / (64 * 48 * 3)));
  EXPECT_GT(psnr, 35.0);
}

TEST(ImageIo, EncodeMatchesFileBytesAndDecodes) {
  const io::Image img = random_image(16, 16, 4, 255, 8);
  const test_support::TempDir dir("texflat_image_io_test_");
  const auto path = dir / "enc.png";
  io::write_image(path.string(), img);
  const std::vector<std::uint8_t> mem = io::encode_image(img);
  EXPECT_EQ(mem, file_bytes(path));  // deterministic, no timestamps
  io::write_image(path.string(), img);
  EXPECT_EQ(mem, file_bytes(path));
  const io::Image back = io::decode_image(mem);
  ASSERT_EQ(back.pixels.size(), img.pixels.size());
  for (size_t i = 0; i < img.pixels.size(); ++i) ASSERT_FLOAT_EQ(back.pixels[i], img.pixels[i]);
  io::WriteImageOptions jpg;
  jpg.format = io::ImageFormat::kJpeg;
  const io::Image from_jpeg = io::decode_image(io::encode_image(img, jpg));
  EXPECT_EQ(from_jpeg.channels, 3);
  EXPECT_EQ(from_jpeg.width, 16);
}

TEST(ImageIo, ErrorsAreTranslated) {
  const io::Image img(4, 4, 3, 0.5f);
  const test_support::TempDir dir("texflat_image_io_test_");
  EXPECT_THROW(io::read_image("/nonexistent/texflat/none.png"), mesh::IoError);
  EXPECT_THROW(io::write_image("/nonexistent/texflat/dir/out.png", img), mesh::IoError);
  EXPECT_THROW(io::write_image((dir / "x.bmpx").string(), img), mesh::InvalidInput);
  io::WriteImageOptions opt;
  opt.bits = 12;
  EXPECT_THROW(io::write_image((dir / "x.png").string(), img, opt), mesh::InvalidInput);
  EXPECT_THROW(io::write_image((dir / "x.png").string(), io::Image()), mesh::InvalidInput);
  EXPECT_THROW(io::decode_image({1, 2, 3, 4}), mesh::IoError);
#ifndef __SANITIZE_ADDRESS__
  // libpng's longjmp out of OpenImageIO 2.4's PNG reader leaks an error string (31 bytes,
  // inside OIIO), which LeakSanitizer reports; the sanitizer build skips this case.
  std::vector<std::uint8_t> truncated = io::encode_image(img);
  truncated.resize(truncated.size() / 2);
  EXPECT_THROW(io::decode_image(truncated), mesh::IoError);
#endif
}

}  // namespace

namespace {

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

}  // namespace

TEST(ImageIo, LargePngIsBoxFilteredWhileDecoding) {
  // 4200 x 4100 > 4096^2 texels: decoded at half size, each texel the mean of 2 x 2.
  io::Image img(4200, 4100, 1);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.at(x, y, 0) = static_cast<float>((x + y) % 2);
  const io::Image back = io::decode_image(io::encode_image(img));
  ASSERT_EQ(back.width, 2100);
  ASSERT_EQ(back.height, 2050);
  EXPECT_FLOAT_EQ(back.at(0, 0, 0), 0.5f);
  EXPECT_FLOAT_EQ(back.at(2099, 2049, 0), 0.5f);
}

TEST(ImageIo, PngIsDecodedAtTheTexelsTheCallerKeeps) {
  // 400 x 300 in 4 x 4 blocks of one value each: any factor dividing 4 keeps the values.
  io::Image img(400, 300, 2);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 2; ++c) img.at(x, y, c) = static_cast<float>(((x / 4 + y / 4 + c) % 5) / 4.0);
  const std::vector<std::uint8_t> png = io::encode_image(img);
  io::DecodeOptions keep;
  keep.keep_texels = 100 * 75;  // factor 4 keeps exactly that many, 5 would keep 80 x 60
  const io::Image full = io::decode_image(png), back = io::decode_image(png, keep);
  ASSERT_EQ(back.width, 100);
  ASSERT_EQ(back.height, 75);
  EXPECT_EQ(back.source_scale, 4);
  for (int y = 0; y < back.height; ++y)
    for (int x = 0; x < back.width; ++x) ASSERT_NEAR(back.at(x, y, 1), full.at(4 * x, 4 * y, 1), 1e-6) << x << " " << y;
  keep.keep_texels = 100 * 75 + 1;  // one more: factor 3, 134 x 100
  const io::Image finer = io::decode_image(png, keep);
  EXPECT_EQ(finer.width, 134);
  EXPECT_EQ(finer.height, 100);
  EXPECT_EQ(finer.source_scale, 3);
  EXPECT_EQ(full.width, 400);  // by default every texel
  EXPECT_EQ(full.source_scale, 1);
}

// An interlaced (Adam7) PNG of w x h grey texels whose value is (x + 2 y) mod 7 / 6.
std::vector<std::uint8_t> interlaced_png(int w, int h) {
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        auto* o = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(p));
        o->insert(o->end(), data, data + n);
      },
      nullptr);
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_ADAM7, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  std::vector<std::uint8_t> pixels(static_cast<size_t>(w) * h);
  std::vector<png_bytep> rows(h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) pixels[static_cast<size_t>(y) * w + x] = static_cast<std::uint8_t>((x + 2 * y) % 7 * 255 / 6);
    rows[y] = pixels.data() + static_cast<size_t>(y) * w;
  }
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// An interlaced PNG that fits in memory is read whole, then box-filtered to the texels the
// caller keeps (it was refused as soon as it was to be filtered at all).
TEST(ImageIo, InterlacedPngIsFilteredToTheTexelsTheCallerKeeps) {
  const std::vector<std::uint8_t> png = interlaced_png(64, 48);
  const io::Image full = io::decode_image(png);
  ASSERT_EQ(full.width, 64);
  EXPECT_FLOAT_EQ(full.at(3, 2, 0), (3 + 4) % 7 * 255 / 6 / 255.0f);
  io::DecodeOptions keep;
  keep.keep_texels = 32 * 24;
  const io::Image half = io::decode_image(png, keep);
  ASSERT_EQ(half.width, 32);
  ASSERT_EQ(half.height, 24);
  EXPECT_EQ(half.source_scale, 2);
  for (int y = 0; y < half.height; ++y)
    for (int x = 0; x < half.width; ++x) {
      const float mean = (full.at(2 * x, 2 * y, 0) + full.at(2 * x + 1, 2 * y, 0) + full.at(2 * x, 2 * y + 1, 0) +
                          full.at(2 * x + 1, 2 * y + 1, 0)) / 4;
      ASSERT_NEAR(half.at(x, y, 0), mean, 1e-6) << x << " " << y;
    }
}

TEST(ImageIo, HugeHeaderWithTruncatedDataIsAnIoError) {
  // A PNG whose IHDR claims 60000 x 60000 (valid CRC) and whose data end at once.
  std::vector<std::uint8_t> png = io::encode_image(io::Image(8, 8, 4, 0.5f));
  const uint32_t side = 60000;
  for (int k = 0; k < 2; ++k)
    for (int b = 0; b < 4; ++b) png[16 + 4 * k + b] = static_cast<std::uint8_t>(side >> (24 - 8 * b));
  const uint32_t crc = crc32(png.data() + 12, 17);  // "IHDR" + 13 bytes
  for (int b = 0; b < 4; ++b) png[29 + b] = static_cast<std::uint8_t>(crc >> (24 - 8 * b));
  png.resize(33 + 20);  // a few bytes of the next chunk
  try {
    io::decode_image(png);
    ADD_FAILURE() << "decoded";
  } catch (const mesh::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("the data end inside the image"), std::string::npos) << e.what();
  }
}
