#include "texture/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "seams/errors.h"

namespace texture {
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
    throw seams::InvalidInput(std::string(fn) + ": image " + std::to_string(image.width) + "x" +
                              std::to_string(image.height) + "x" +
                              std::to_string(image.channels) + " with " +
                              std::to_string(image.pixels.size()) +
                              " values is empty or inconsistent (1..4 channels)");
  }
  if (options.bits != 8 && options.bits != 16) {
    throw seams::InvalidInput(std::string(fn) + ": bits = " + std::to_string(options.bits) +
                              ", expected 8 or 16");
  }
  if (options.jpeg_quality < 1 || options.jpeg_quality > 100) {
    throw seams::InvalidInput(std::string(fn) + ": jpeg_quality = " +
                              std::to_string(options.jpeg_quality) + ", expected 1..100");
  }
}

// Quantizes ourselves (clamp, round half up) so the bytes never depend on OIIO's conversion.
// JPEG keeps at most 3 channels (alpha dropped) and always 8 bits.
void write_to(OIIO::ImageOutput& out, const std::string& name, const Image& image,
              const WriteImageOptions& options, ImageFormat format, const std::string& what) {
  const bool jpeg = format == ImageFormat::kJpeg;
  const int channels = jpeg ? std::min(image.channels, image.channels == 2 ? 1 : 3) : image.channels;
  const int bits = jpeg ? 8 : options.bits;
  const OIIO::TypeDesc type = bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(image.width, image.height, channels, type);
  spec.attribute("oiio:ColorSpace", options.srgb ? "sRGB" : "linear");
  // The buffer holds straight (unassociated) alpha, as glTF images do: no premultiplication.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  if (jpeg) spec.attribute("Compression", "jpeg:" + std::to_string(options.jpeg_quality));

  const size_t n = static_cast<size_t>(image.width) * image.height;
  const double maxv = bits == 16 ? 65535.0 : 255.0;
  auto quantize = [&](float v) {
    double x = std::isfinite(v) ? std::clamp(static_cast<double>(v), 0.0, 1.0) : 0.0;
    return static_cast<unsigned>(std::floor(x * maxv + 0.5));
  };
  std::vector<unsigned char> bytes8;
  std::vector<unsigned short> bytes16;
  if (bits == 16) bytes16.resize(n * channels); else bytes8.resize(n * channels);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < channels; ++c) {
      const unsigned q = quantize(image.pixels[i * image.channels + c]);
      if (bits == 16) bytes16[i * channels + c] = static_cast<unsigned short>(q);
      else bytes8[i * channels + c] = static_cast<unsigned char>(q);
    }
  }
  if (!out.open(name, spec)) {
    throw seams::IoError("write_image: cannot open " + what + ": " + out.geterror());
  }
  const void* data = bits == 16 ? static_cast<const void*>(bytes16.data())
                                : static_cast<const void*>(bytes8.data());
  if (!out.write_image(type, data)) {
    const std::string err = out.geterror();
    out.close();
    throw seams::IoError("write_image: writing " + what + " failed: " + err);
  }
  if (!out.close()) {
    throw seams::IoError("write_image: closing " + what + " failed: " + out.geterror());
  }
}

Image read_from(OIIO::ImageInput& in, const std::string& what) {
  const OIIO::ImageSpec& spec = in.spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1) {
    throw seams::IoError("read_image: " + what + " has an unsupported shape " +
                         std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                         std::to_string(spec.nchannels));
  }
  Image image(spec.width, spec.height, spec.nchannels);
  if (!in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    const std::string err = in.geterror();
    in.close();
    throw seams::IoError("read_image: reading " + what + " failed: " + err);
  }
  in.close();
  return image;
}

OIIO::ImageSpec read_config() {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // keep straight alpha as stored
  return config;
}

}  // namespace

void write_image(const std::string& path, const Image& image, const WriteImageOptions& options) {
  check_writable("write_image", image, options);
  const std::string ext = lower_extension(path);
  ImageFormat format;
  if (ext == "png") format = ImageFormat::kPng;
  else if (ext == "jpg" || ext == "jpeg") format = ImageFormat::kJpeg;
  else throw seams::InvalidInput("write_image: " + path + ": unknown extension '" + ext +
                                 "', expected .png, .jpg or .jpeg");
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw seams::IoError("write_image: no writer for " + path + ": " + OIIO::geterror());
  write_to(*out, path, image, options, format, path);
}

std::vector<std::uint8_t> encode_image(const Image& image, const WriteImageOptions& options) {
  check_writable("encode_image", image, options);
  const std::string name = options.format == ImageFormat::kJpeg ? "memory.jpg" : "memory.png";
  std::vector<unsigned char> buffer;
  OIIO::Filesystem::IOVecOutput proxy(buffer);
  auto out = OIIO::ImageOutput::create(name, &proxy);
  if (!out) throw seams::IoError("encode_image: no writer: " + OIIO::geterror());
  write_to(*out, name, image, options, options.format, "memory image");
  return std::vector<std::uint8_t>(buffer.begin(), buffer.end());
}

Image read_image(const std::string& path) {
  const OIIO::ImageSpec config = read_config();
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw seams::IoError("read_image: cannot open " + path + ": " + OIIO::geterror());
  return read_from(*in, path);
}

Image decode_image(const std::vector<std::uint8_t>& bytes) {
  std::string name;
  if (bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' && bytes[2] == 'N' && bytes[3] == 'G') {
    name = "memory.png";
  } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    name = "memory.jpg";
  } else {
    throw seams::IoError("decode_image: " + std::to_string(bytes.size()) +
                         " bytes are neither PNG nor JPEG");
  }
  OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
  OIIO::ImageSpec config = read_config();
  // The reader takes the proxy from the configuration hints (a proxy passed beside them is
  // replaced by the hint's, which would be none).
  OIIO::Filesystem::IOProxy* proxy_ptr = &proxy;
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_ptr);
  auto in = OIIO::ImageInput::open(name, &config, &proxy);
  if (!in) throw seams::IoError("decode_image: cannot decode " + name + ": " + OIIO::geterror());
  return read_from(*in, "in-memory " + name);
}

}  // namespace texture
