#pragma once
// Images of texflat and their file I/O (OpenImageIO underneath; its headers stay in the .cpp).
//
// An Image holds the pixel values as stored in the file, normalized to [0,1] floats
// (8-bit 255 -> 1, 16-bit 65535 -> 1); no colour-space conversion happens on reading or
// writing: a baseColor image holds sRGB-encoded values, data maps linear values.
#include <array>
#include <cstdint>
#include <string>
#include <span>
#include <vector>

namespace io {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  int source_scale = 1;       // decoded box-filtered from a file this many times larger per side
  std::vector<float> pixels;  // width * height * channels, row-major, top row first
                              // (glTF: v = 0 is the top row), channels interleaved

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f);  // pixels in transparent huge pages (huge_pages.h)
  bool empty() const { return pixels.empty(); }
  size_t index(int x, int y, int c = 0) const {
    return (static_cast<size_t>(y) * width + x) * channels + c;
  }
  float& at(int x, int y, int c) { return pixels[index(x, y, c)]; }
  float at(int x, int y, int c) const { return pixels[index(x, y, c)]; }
};

enum class ImageFormat { kPng, kJpeg };

using Rgba8 = std::array<std::uint8_t, 4>;  // a colour, 8 bits per channel

struct WriteImageOptions {
  ImageFormat format = ImageFormat::kPng;  // write_image: taken from the file extension
                                           // (.png, .jpg/.jpeg) instead; encode_image uses this
  int bits = 8;            // 8 or 16 (PNG only; JPEG is always 8)
  int jpeg_quality = 95;   // 1..100
  bool srgb = true;        // tag the file as sRGB (colour) or linear (data maps); values are
                           // written as they are either way
  // PNG at 8 bits only: a palette image of these colours (1..256; alpha 255 for an image
  // without alpha), each texel the nearest of them (ties: the first). A palette image stores
  // one byte a texel instead of one a channel. Empty: one value per channel.
  std::vector<Rgba8> palette;
  // The palette is used only when it moves the values by at most this RMS (8-bit levels, over
  // the colour and alpha channels): blends a filtered bake made between the palette's colours
  // would otherwise turn into bands. Above it, one value per channel.
  double max_palette_error = 3.0;
  // The texels whose distance counts (non-zero flags, one a texel; empty: all): a bake's
  // chart texels. The fill around the charts is a blur of their colours that only mip levels
  // see; its blends must not refuse a palette the charts keep.
  std::span<const std::uint8_t> palette_texels;
};

// Writes image to path (PNG or JPEG by extension, case-insensitive). JPEG drops an alpha
// channel. Values are clamped to [0,1] and rounded. The output depends only on the pixels
// and the options (no timestamps), so equal images give byte-identical files.
// Throws mesh::InvalidInput for an empty image, bad channel count (1..4), bits other than
// 8/16 or an unknown extension; mesh::IoError (with OpenImageIO's message) when writing fails.
void write_image(const std::string& path, const Image& image, const WriteImageOptions& options = {});

// The same as write_image, into memory (for GLB-embedded images); options.format selects
// PNG or JPEG.
std::vector<std::uint8_t> encode_image(const Image& image, const WriteImageOptions& options = {});

// The colour table of a palette PNG (tRNS alpha applied, 255 where it has none); empty for
// any other PNG or for bytes that are not a PNG.
std::vector<Rgba8> png_palette(const std::vector<std::uint8_t>& bytes);

// Reads any format OpenImageIO reads (PNG, JPEG, ...), first subimage, all channels.
// Throws mesh::IoError naming the path and OpenImageIO's message.
Image read_image(const std::string& path);

struct DecodeOptions {
  // PNG: the texels the caller can use; the image is box-filtered while it is read by the
  // largest integer factor that keeps at least this many (0: every texel), so a 16384^2
  // texture baked into a 2048^2 atlas costs 2048^2 texels. JPEG: ignored (full size).
  long long keep_texels = 0;
};

// Decodes an in-memory PNG or JPEG (e.g. a glTF bufferView image). A PNG larger than 4096^2
// texels is box-filtered down to at most that while it is read. Throws mesh::IoError.
Image decode_image(const std::vector<std::uint8_t>& bytes, const DecodeOptions& options = {});

}  // namespace io
