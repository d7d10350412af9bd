#include "texture/io/base64.h"

namespace io {

std::string base64(const unsigned char* bytes, size_t size) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const uint32_t n = (uint32_t{bytes[i]} << 16) | (uint32_t{i + 1 < size ? bytes[i + 1] : 0u} << 8) |
                       uint32_t{i + 2 < size ? bytes[i + 2] : 0u};
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < size ? table[(n >> 6) & 63] : '=';
    out += i + 2 < size ? table[n & 63] : '=';
  }
  return out;
}

}  // namespace io
