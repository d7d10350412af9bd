#include "texture/io/image_io.h"

#include <dlfcn.h>
#include <png.h>
#include <zlib.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <functional>
#include <optional>
#include <string>

#include "seams/mesh/errors.h"
#include "seams/mesh/huge_pages.h"
#include "texture/io/oiio_module/oiio_module.h"
#include "texture/io/read_regular_file.h"

namespace io {
namespace {

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of("/\\");
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

void check_writable(const char* fn, const Image& image, const WriteImageOptions& options) {
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height * image.channels) {
    throw mesh::InvalidInput(std::string(fn) + ": image " + std::to_string(image.width) + "x" +
                              std::to_string(image.height) + "x" +
                              std::to_string(image.channels) + " with " +
                              std::to_string(image.pixels.size()) +
                              " values is empty or inconsistent (1..4 channels)");
  }
  if (options.bits != 8 && options.bits != 16) {
    throw mesh::InvalidInput(std::string(fn) + ": bits = " + std::to_string(options.bits) +
                              ", expected 8 or 16");
  }
  if (!options.palette.empty() && (options.palette.size() > 256 || options.bits != 8 ||
                                   options.format != ImageFormat::kPng)) {
    throw mesh::InvalidInput(std::string(fn) + ": a palette of " + std::to_string(options.palette.size()) +
                              " colours at " + std::to_string(options.bits) +
                              " bits, expected 1..256 colours in an 8-bit PNG");
  }
  if (options.jpeg_quality < 1 || options.jpeg_quality > 100) {
    throw mesh::InvalidInput(std::string(fn) + ": jpeg_quality = " +
                              std::to_string(options.jpeg_quality) + ", expected 1..100");
  }
}

// Quantizes ourselves (clamp, round half up) so the bytes never depend on a codec's
// conversion. JPEG keeps at most 3 channels (alpha dropped) and always 8 bits. 16-bit
// values are stored big-endian for PNG (its byte order), native for OpenImageIO.
struct Quantized {
  int channels = 0, bits = 8;
  std::vector<unsigned char> bytes;  // rows top first, channels interleaved
};

Quantized quantize(const Image& image, int channels, int bits, bool big_endian) {
  Quantized q;
  q.channels = channels;
  q.bits = bits;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  const float maxv = bits == 16 ? 65535.0f : 255.0f;
  const int bytes_per_value = bits / 8;
  mesh::assign_advised(q.bytes, n * channels * bytes_per_value, static_cast<unsigned char>(0));
  if (bits == 8 && channels == image.channels) {  // the common case, one value after another
    const float* in = image.pixels.data();
    unsigned char* out = q.bytes.data();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n * channels, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k) {
        const float x = std::isfinite(in[k]) ? std::clamp(in[k], 0.0f, 1.0f) : 0.0f;
        out[k] = static_cast<unsigned char>(x * 255.0f + 0.5f);
      }
    });
    return q;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      for (int c = 0; c < channels; ++c) {
        float x = image.pixels[i * image.channels + c];
        x = std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f;
        const unsigned value = static_cast<unsigned>(x * maxv + 0.5f);
        unsigned char* out = &q.bytes[(i * channels + c) * bytes_per_value];
        if (bits == 8) {
          out[0] = static_cast<unsigned char>(value);
        } else {
          const unsigned short v16 = static_cast<unsigned short>(value);
          if (big_endian) {
            out[0] = static_cast<unsigned char>(v16 >> 8);
            out[1] = static_cast<unsigned char>(v16 & 0xFF);
          } else {
            std::memcpy(out, &v16, 2);
          }
        }
      }
    }
  });
  return q;
}

// ---- PNG, with libpng: the format of every baked image, kept off OpenImageIO's load cost.

struct PngError {
  std::string message;
  std::jmp_buf jump;
};

void png_error_to(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  e->message = message ? message : "unknown libpng error";
  std::longjmp(e->jump, 1);
}

void png_ignore_warning(png_structp, png_const_charp) {}

void png_append(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}

void png_no_flush(png_structp) {}

// How png_image_data filters and deflates an image, chosen per image: palette indices
// unfiltered (a difference of two indices means nothing; the PNG specification's advice),
// other images with "up" (as small as libpng's adaptive choice on atlases, and faster); zlib's
// best level up to kBestLevelTexels texels, where it costs little time (on a 2048^2 palette
// atlas it saves 4% of the bytes for three times the write time), else its default.
struct PngPacking {
  std::uint8_t filter = 2;  // PNG filter type of every row: 0 none, 2 up
  int level = Z_DEFAULT_COMPRESSION;
};
constexpr long long kBestLevelTexels = 1 << 20;

PngPacking png_packing(const Image& image, bool palette) {
  const bool small = static_cast<long long>(image.width) * image.height <= kBestLevelTexels;
  return {static_cast<std::uint8_t>(palette ? 0 : 2), small ? Z_BEST_COMPRESSION : Z_DEFAULT_COMPRESSION};
}

// The PNG image data (the IDAT chunks' zlib stream) of rows of row_bytes bytes, every row
// filtered as `packing` says. Blocks of rows (at least 128 rows and 1 MiB) are deflated in
// parallel, each ending on a byte boundary (a sync flush), so their raw streams join into one
// stream; blocks do not depend on the thread count, so equal images give equal bytes on every
// machine, and a small image is one block (each block restarts the compressor's dictionary).
std::vector<std::uint8_t> png_image_data(const std::uint8_t* pixels, size_t row_bytes, int height, PngPacking packing) {
  const int block_rows = std::max(128, static_cast<int>((size_t{1} << 20) / std::max<size_t>(row_bytes, 1)));
  const int blocks = std::max(1, (height + block_rows - 1) / block_rows);
  std::vector<std::vector<std::uint8_t>> compressed(blocks);
  std::vector<uLong> checksum(blocks);
  std::vector<size_t> length(blocks);
  bool failed = false;
  tbb::parallel_for(0, blocks, [&](int b) {
    const int y0 = b * block_rows, y1 = std::min(height, y0 + block_rows);
    std::vector<std::uint8_t> filtered(static_cast<size_t>(y1 - y0) * (row_bytes + 1));
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* out = filtered.data() + static_cast<size_t>(y - y0) * (row_bytes + 1);
      const std::uint8_t* row = pixels + static_cast<size_t>(y) * row_bytes;
      out[0] = packing.filter;
      if (y == 0 || packing.filter == 0) {
        std::memcpy(out + 1, row, row_bytes);
      } else {
        for (size_t i = 0; i < row_bytes; ++i) out[1 + i] = static_cast<std::uint8_t>(row[i] - row[i - row_bytes]);
      }
    }
    checksum[b] = adler32(adler32(0L, Z_NULL, 0), filtered.data(), static_cast<uInt>(filtered.size()));
    length[b] = filtered.size();
    z_stream z{};
    if (deflateInit2(&z, packing.level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
      failed = true;
      return;
    }
    compressed[b].resize(deflateBound(&z, filtered.size()) + 16);
    z.next_in = filtered.data();
    z.avail_in = static_cast<uInt>(filtered.size());
    z.next_out = compressed[b].data();
    z.avail_out = static_cast<uInt>(compressed[b].size());
    const int status = deflate(&z, b + 1 == blocks ? Z_FINISH : Z_SYNC_FLUSH);
    if ((b + 1 == blocks ? status != Z_STREAM_END : status != Z_OK) || z.avail_in != 0) failed = true;
    compressed[b].resize(compressed[b].size() - z.avail_out);
    deflateEnd(&z);
  });
  if (failed) throw mesh::IoError("encode_image: zlib could not compress the image");
  // zlib header: deflate, 32K window, and the level's flag (informative only): best or default.
  std::vector<std::uint8_t> out = {0x78, static_cast<std::uint8_t>(packing.level == Z_BEST_COMPRESSION ? 0xda : 0x9c)};
  uLong adler = checksum[0];
  for (int b = 0; b < blocks; ++b) {
    out.insert(out.end(), compressed[b].begin(), compressed[b].end());
    if (b > 0) adler = adler32_combine(adler, checksum[b], static_cast<z_off_t>(length[b]));
  }
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(adler >> shift));
  return out;
}

// The palette index of each texel of q (8 bits): the nearest colour by squared RGBA distance,
// ties to the first; empty when the RMS distance (in 8-bit levels, over the image's colour
// and alpha channels, and over the counted texels when their flags are given, one a texel)
// exceeds max_error, for an image the palette would not keep. Texels
// repeat their neighbours' colours, so each band keeps the last colours it looked up in a
// small table and searches the palette only for new ones. Integer sums: the choice does not
// depend on the thread count.
std::optional<Quantized> palette_indices(const Quantized& q, int width, int height, const std::vector<Rgba8>& palette,
                                         double max_error, std::span<const std::uint8_t> counted) {
  Quantized out;
  out.channels = 1;
  const size_t n = static_cast<size_t>(width) * height;
  mesh::assign_advised(out.bytes, n, static_cast<unsigned char>(0));
  struct Nearest {
    int index = -1;
    int distance = 0;
  };
  auto nearest = [&](const Rgba8& c) {
    Nearest best{0, std::numeric_limits<int>::max()};
    for (size_t k = 0; k < palette.size(); ++k) {
      int d = 0;
      for (int i = 0; i < 4; ++i) d += (c[i] - palette[k][i]) * (c[i] - palette[k][i]);
      if (d < best.distance) best = {static_cast<int>(k), d};
    }
    return best;
  };
  const bool grey = q.channels <= 2, alpha = q.channels == 2 || q.channels == 4;
  constexpr int kCache = 1 << 12;
  const bool all = counted.size() != n;
  const std::uint64_t squared = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, n, 1 << 16), std::uint64_t{0},
      [&](const tbb::blocked_range<size_t>& r, std::uint64_t sum) {
        std::vector<std::uint32_t> key(kCache, 0);
        std::vector<Nearest> found(kCache);
        for (size_t t = r.begin(); t < r.end(); ++t) {
          const unsigned char* v = q.bytes.data() + t * q.channels;
          const Rgba8 c = {v[0], grey ? v[0] : v[1], grey ? v[0] : v[2], alpha ? v[q.channels - 1] : std::uint8_t{255}};
          const std::uint32_t packed = std::uint32_t{c[0]} | std::uint32_t{c[1]} << 8 | std::uint32_t{c[2]} << 16 |
                                       std::uint32_t{c[3]} << 24;
          const size_t slot = (packed * 2654435761u) >> 20;
          if (found[slot].index < 0 || key[slot] != packed) key[slot] = packed, found[slot] = nearest(c);
          out.bytes[t] = static_cast<unsigned char>(found[slot].index);
          if (all || counted[t]) sum += static_cast<std::uint64_t>(found[slot].distance);
        }
        return sum;
      },
      std::plus<>());
  const size_t texels = all ? n : static_cast<size_t>(std::count_if(counted.begin(), counted.end(), [](std::uint8_t c) { return c != 0; }));
  const double values = static_cast<double>(texels) * (alpha ? 4 : 3);
  if (texels > 0 && std::sqrt(static_cast<double>(squared) / values) > max_error) return std::nullopt;
  return out;
}

// PNG bytes of the image; the colour space is tagged sRGB (sRGB, gAMA and cHRM chunks) or
// linear (gAMA 1.0). No time or text chunk: equal images give equal bytes. libpng writes
// the header chunks and the chunk framing; the image data come from png_image_data.
std::vector<std::uint8_t> encode_png(const Image& image, const WriteImageOptions& options) {
  const int bits = options.bits;
  Quantized q = quantize(image, image.channels, bits, /*big_endian=*/true);
  std::vector<Rgba8> palette;
  if (!options.palette.empty()) {
    if (std::optional<Quantized> indices =
            palette_indices(q, image.width, image.height, options.palette, options.max_palette_error,
                            options.palette_texels)) {
      q = std::move(*indices);
      palette = options.palette;
    }
  }
  const size_t row_bytes = static_cast<size_t>(image.width) * q.channels * (bits / 8);
  const PngPacking packing = png_packing(image, !palette.empty());
  const std::vector<std::uint8_t> data = png_image_data(q.bytes.data(), row_bytes, image.height, packing);
  std::vector<std::uint8_t> out;
  PngError error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, png_error_to, png_ignore_warning);
  if (!png) throw mesh::IoError("encode_image: libpng could not start");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(error.jump)) {
    png_destroy_write_struct(&png, &info);
    throw mesh::IoError("encode_image: libpng: " + error.message);
  }
  static const int color_types[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                    PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_write_fn(png, &out, png_append, png_no_flush);
  png_set_IHDR(png, info, image.width, image.height, bits,
               palette.empty() ? color_types[q.channels - 1] : PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  std::vector<png_color> colours;
  std::vector<png_byte> alphas;  // up to the last colour that is not opaque
  for (const Rgba8& c : palette) {
    colours.push_back({c[0], c[1], c[2]});
    alphas.push_back(c[3]);
  }
  while (!alphas.empty() && alphas.back() == 255) alphas.pop_back();
  if (!colours.empty()) png_set_PLTE(png, info, colours.data(), static_cast<int>(colours.size()));
  if (!alphas.empty()) png_set_tRNS(png, info, alphas.data(), static_cast<int>(alphas.size()), nullptr);
  if (options.srgb)
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  else
    png_set_gAMA_fixed(png, info, PNG_FP_1);
  png_write_info(png, info);
  static const png_byte idat[5] = "IDAT", iend[5] = "IEND";
  constexpr size_t kChunk = 1 << 20;
  for (size_t at = 0; at < data.size(); at += kChunk)
    png_write_chunk(png, idat, data.data() + at, std::min(kChunk, data.size() - at));
  png_write_chunk(png, iend, nullptr, 0);
  png_destroy_write_struct(&png, &info);
  return out;
}

struct PngReader {
  const std::uint8_t* data;
  size_t size, offset;
};

void png_take(png_structp png, png_bytep out, png_size_t length) {
  auto* r = static_cast<PngReader*>(png_get_io_ptr(png));
  if (r->size - r->offset < length) png_error(png, "the data end inside the image");
  std::memcpy(out, r->data + r->offset, length);
  r->offset += length;
}

bool is_png(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0;
}

}  // namespace

std::vector<Rgba8> png_palette(const std::vector<std::uint8_t>& bytes) {
  if (!is_png(bytes)) return {};
  PngReader reader{bytes.data(), bytes.size(), 0};
  PngError error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, png_error_to, png_ignore_warning);
  if (!png) return {};
  png_infop info = png_create_info_struct(png);
  std::vector<Rgba8> out;
  if (!info || setjmp(error.jump)) {  // a damaged PNG has no palette to keep; its decoding reports why
    png_destroy_read_struct(&png, &info, nullptr);
    return {};
  }
  png_set_read_fn(png, &reader, png_take);
  png_read_info(png, info);
  png_colorp colours = nullptr;
  int count = 0;
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_PALETTE && png_get_PLTE(png, info, &colours, &count)) {
    png_bytep alphas = nullptr;
    int alpha_count = 0;
    if (!png_get_tRNS(png, info, &alphas, &alpha_count, nullptr)) alpha_count = 0;
    for (int k = 0; k < count; ++k)
      out.push_back({colours[k].red, colours[k].green, colours[k].blue, k < alpha_count ? alphas[k] : png_byte{255}});
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

namespace {

// Decoded images hold at most this many texels (4096^2, 256 MB as float RGBA): larger ones are
// box-filtered down by an integer factor while they are read, row by row, so a 16384^2
// texture costs its rows, not 4 GB. No bake needs more (its atlas is at most 16384^2 texels,
// and one texture rarely maps onto more than a part of it).
constexpr long long kMaxDecodedTexels = 1LL << 24;

long long texels_at(long long width, long long height, int f) { return ((width + f - 1) / f) * ((height + f - 1) / f); }

// The smallest integer factor bringing width x height to at most kMaxDecodedTexels, raised
// while the next one still keeps keep_texels (0: not raised).
int downsample_factor(long long width, long long height, long long keep_texels) {
  int f = 1;
  while (texels_at(width, height, f) > kMaxDecodedTexels) ++f;
  if (keep_texels <= 0) return f;
  while (f < std::max(width, height) && texels_at(width, height, f + 1) >= keep_texels) ++f;
  return f;
}

// The stored values as floats in [0,1]: palettes and low bit depths expanded, a tRNS chunk
// made an alpha channel, no gamma or colour conversion; downsampled (box filter) when larger
// than kMaxDecodedTexels. The header's size is checked before anything is allocated.
Image decode_png(const std::vector<std::uint8_t>& bytes, const std::string& what, long long keep_texels) {
  PngReader reader{bytes.data(), bytes.size(), 0};
  PngError error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, png_error_to, png_ignore_warning);
  if (!png) throw mesh::IoError("read_image: libpng could not start for " + what);
  png_infop info = png_create_info_struct(png);
  Image image;
  std::vector<unsigned char> row;
  std::vector<float> sum;  // one output row of sums
  std::vector<png_bytep> rows;
  if (!info || setjmp(error.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw mesh::IoError("read_image: reading " + what + " failed: " + error.message);
  }
  png_set_read_fn(png, &reader, png_take);
  png_set_user_limits(png, 1 << 20, 1 << 20);  // texels per side; larger is refused from the header
  png_read_info(png, info);
  png_set_expand(png);  // palette -> RGB, gray < 8 bits -> 8, tRNS -> alpha
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int width = static_cast<int>(png_get_image_width(png, info));
  const int height = static_cast<int>(png_get_image_height(png, info));
  const int channels = png_get_channels(png, info), bits = png_get_bit_depth(png, info);
  const int f = downsample_factor(width, height, keep_texels);
  // An interlaced image is read whole before it is filtered: only one too large to hold
  // (above kMaxDecodedTexels) is refused, not one the caller merely keeps fewer texels of.
  if (passes > 1 && downsample_factor(width, height, 0) > 1) png_error(png, "interlaced and too large to decode row by row");
  const int ow = (width + f - 1) / f, oh = (height + f - 1) / f;
  image = Image(ow, oh, channels);
  image.source_scale = f;
  row.resize(png_get_rowbytes(png, info) * (passes > 1 ? height : 1));
  rows.resize(passes > 1 ? height : 0);
  for (size_t y = 0; y < rows.size(); ++y) rows[y] = row.data() + y * png_get_rowbytes(png, info);
  if (passes > 1) png_read_image(png, rows.data());  // interlaced: only at full size (f == 1)
  sum.assign(static_cast<size_t>(ow) * channels, 0.0f);
  for (int y = 0; y < height; ++y) {
    const unsigned char* r = passes > 1 ? rows[y] : row.data();
    if (passes == 1) png_read_row(png, row.data(), nullptr);
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < channels; ++c) {
        const size_t i = static_cast<size_t>(x) * channels + c;
        sum[static_cast<size_t>(x / f) * channels + c] +=
            bits == 16 ? static_cast<float>((r[2 * i] << 8 | r[2 * i + 1]) / 65535.0) : static_cast<float>(r[i] / 255.0);
      }
    if (y % f != f - 1 && y != height - 1) continue;
    const int rows_in = y % f + 1;  // a block of f rows (fewer at the bottom edge)
    for (int ox = 0; ox < ow; ++ox) {
      const int cols_in = std::min(f, width - ox * f);
      for (int c = 0; c < channels; ++c)
        image.at(ox, y / f, c) = sum[static_cast<size_t>(ox) * channels + c] / static_cast<float>(rows_in * cols_in);
    }
    std::fill(sum.begin(), sum.end(), 0.0f);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return image;
}

// ---- Every other format, with OpenImageIO, loaded on first use.

struct OiioModule {
  texflat_oiio_read_fn read = nullptr;
  texflat_oiio_write_fn write = nullptr;
  texflat_oiio_free_fn free = nullptr;
  std::string error;
};

// The module beside the build's libraries, else the installed one (paths fixed at build time).
const OiioModule& oiio_module() {
  static OiioModule module;
  static std::once_flag once;
  std::call_once(once, [] {
    void* handle = nullptr;
    std::string tried;
    for (const char* path : {TEXFLAT_OIIO_MODULE_BUILD, TEXFLAT_OIIO_MODULE_INSTALLED}) {
      handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
      const char* why = dlerror();
      if (!tried.empty()) tried += "; ";
      tried += why ? why : path;
    }
    if (!handle) {
      module.error = "the OpenImageIO module could not be loaded (" + tried + ")";
      return;
    }
    module.read = reinterpret_cast<texflat_oiio_read_fn>(dlsym(handle, "texflat_oiio_read"));
    module.write = reinterpret_cast<texflat_oiio_write_fn>(dlsym(handle, "texflat_oiio_write"));
    module.free = reinterpret_cast<texflat_oiio_free_fn>(dlsym(handle, "texflat_oiio_free"));
    if (!module.read || !module.write || !module.free) module.error = "the OpenImageIO module lacks its functions";
  });
  if (!module.error.empty()) throw mesh::IoError("image I/O: " + module.error);
  return module;
}

std::string take_error(const OiioModule& module, char* error) {
  std::string message = error ? error : "unknown OpenImageIO error";
  module.free(error);
  return message;
}

Image oiio_read(const std::string& path, const std::vector<std::uint8_t>* bytes, const std::string& what) {
  const OiioModule& module = oiio_module();
  int width = 0, height = 0, channels = 0;
  float* pixels = nullptr;
  char* error = nullptr;
  if (module.read(path.c_str(), bytes ? bytes->data() : nullptr, bytes ? bytes->size() : 0, &width, &height,
                  &channels, &pixels, &error) != 0)
    throw mesh::IoError("read_image: cannot read " + what + ": " + take_error(module, error));
  Image image(width, height, channels);
  std::memcpy(image.pixels.data(), pixels, image.pixels.size() * sizeof(float));
  module.free(pixels);
  return image;
}

// JPEG through the module: 8 bits, alpha dropped.
std::vector<std::uint8_t> oiio_write_jpeg(const std::string& path, bool to_memory, const Image& image,
                                          const WriteImageOptions& options) {
  const int channels = std::min(image.channels, image.channels == 2 ? 1 : 3);
  const Quantized q = quantize(image, channels, 8, /*big_endian=*/false);
  const OiioModule& module = oiio_module();
  unsigned char* out = nullptr;
  size_t size = 0;
  char* error = nullptr;
  if (module.write(path.c_str(), image.width, image.height, channels, 8, q.bytes.data(), options.srgb ? 1 : 0,
                   options.jpeg_quality, to_memory ? &out : nullptr, to_memory ? &size : nullptr, &error) != 0)
    throw mesh::IoError("write_image: " + (to_memory ? std::string("memory image") : path) + ": " +
                         take_error(module, error));
  std::vector<std::uint8_t> bytes;
  if (out) {
    bytes.assign(out, out + size);
    module.free(out);
  }
  return bytes;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  ReadFileResult r = read_regular_file(path);
  if (r.status != ReadFileStatus::kOk) throw mesh::IoError("read_image: cannot read " + path + ": " + r.message);
  return std::move(r.bytes);
}

}  // namespace

void write_image(const std::string& path, const Image& image, const WriteImageOptions& options) {
  check_writable("write_image", image, options);
  const std::string ext = lower_extension(path);
  if (ext == "jpg" || ext == "jpeg") {
    oiio_write_jpeg(path, false, image, options);
    return;
  }
  if (ext != "png")
    throw mesh::InvalidInput("write_image: " + path + ": unknown extension '" + ext +
                              "', expected .png, .jpg or .jpeg");
  const std::vector<std::uint8_t> bytes = encode_png(image, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw mesh::IoError("write_image: cannot open " + path + ": " + std::strerror(errno));
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw mesh::IoError("write_image: writing " + path + " failed: " + std::strerror(errno));
}

Image::Image(int w, int h, int c, float fill) : width(w), height(h), channels(c) {
  mesh::assign_advised(pixels, static_cast<size_t>(w) * h * c, fill);
}

std::vector<std::uint8_t> encode_image(const Image& image, const WriteImageOptions& options) {
  check_writable("encode_image", image, options);
  if (options.format == ImageFormat::kJpeg) return oiio_write_jpeg("memory.jpg", true, image, options);
  return encode_png(image, options);
}

Image read_image(const std::string& path) {
  // Read through read_regular_file even when OpenImageIO decodes it: a FIFO or device
  // must be refused, not opened.
  const std::vector<std::uint8_t> bytes = read_file(path);
  if (is_png(bytes)) return decode_png(bytes, path, 0);
  return oiio_read(path, nullptr, path);
}

Image decode_image(const std::vector<std::uint8_t>& bytes, const DecodeOptions& options) {
  if (is_png(bytes)) return decode_png(bytes, "in-memory memory.png", options.keep_texels);
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF)
    return oiio_read("memory.jpg", &bytes, "in-memory memory.jpg");
  throw mesh::IoError("decode_image: " + std::to_string(bytes.size()) + " bytes are neither PNG nor JPEG");
}

}  // namespace io
