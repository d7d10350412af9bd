#include "texture/io/oiio_module/oiio_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

char* copy_string(const std::string& s) {
  char* out = static_cast<char*>(std::malloc(s.size() + 1));
  if (out) std::memcpy(out, s.c_str(), s.size() + 1);
  return out;
}

int fail(char** error, const std::string& message) {
  if (error) *error = copy_string(message);
  return 1;
}

OIIO::ImageSpec read_config() {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // keep straight alpha as stored
  return config;
}

}  // namespace

extern "C" {

int texflat_oiio_read(const char* path, const unsigned char* bytes, size_t size, int* width, int* height,
                      int* channels, float** pixels, char** error) {
  OIIO::ImageSpec config = read_config();
  std::unique_ptr<OIIO::ImageInput> in;
  OIIO::Filesystem::IOMemReader proxy(bytes, size);
  if (bytes) {
    // The reader takes the proxy from the configuration hints (a proxy passed beside them is
    // replaced by the hint's, which would be none).
    OIIO::Filesystem::IOProxy* proxy_ptr = &proxy;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_ptr);
    in = OIIO::ImageInput::open(path, &config, &proxy);
  } else {
    in = OIIO::ImageInput::open(path, &config);
  }
  if (!in) return fail(error, OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1)
    return fail(error, "unsupported shape " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                           std::to_string(spec.nchannels));
  const size_t n = static_cast<size_t>(spec.width) * spec.height * spec.nchannels;
  float* data = static_cast<float*>(std::malloc(n * sizeof(float)));
  if (!data) return fail(error, "out of memory");
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data)) {
    std::free(data);
    return fail(error, in->geterror());
  }
  in->close();
  *width = spec.width;
  *height = spec.height;
  *channels = spec.nchannels;
  *pixels = data;
  return 0;
}

int texflat_oiio_write(const char* path, int width, int height, int channels, int bits, const void* data, int srgb,
                       int jpeg_quality, unsigned char** out, size_t* out_size, char** error) {
  const OIIO::TypeDesc type = bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(width, height, channels, type);
  spec.attribute("oiio:ColorSpace", srgb ? "sRGB" : "linear");
  // The buffer holds straight (unassociated) alpha, as glTF images do: no premultiplication.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  spec.attribute("Compression", "jpeg:" + std::to_string(jpeg_quality));
  std::vector<unsigned char> buffer;
  OIIO::Filesystem::IOVecOutput proxy(buffer);
  auto writer = out ? OIIO::ImageOutput::create(path, &proxy) : OIIO::ImageOutput::create(path);
  if (!writer) return fail(error, "no writer: " + OIIO::geterror());
  if (!writer->open(path, spec)) return fail(error, "cannot open: " + writer->geterror());
  if (!writer->write_image(type, data)) {
    const std::string message = writer->geterror();
    writer->close();
    return fail(error, "writing failed: " + message);
  }
  if (!writer->close()) return fail(error, "closing failed: " + writer->geterror());
  if (out) {
    *out = static_cast<unsigned char*>(std::malloc(buffer.empty() ? 1 : buffer.size()));
    if (!*out) return fail(error, "out of memory");
    std::memcpy(*out, buffer.data(), buffer.size());
    *out_size = buffer.size();
  }
  return 0;
}

void texflat_oiio_free(void* p) { std::free(p); }
}
