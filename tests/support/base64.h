#pragma once
// Base64 (RFC 4648, with padding) of bytes, for the data: URIs of test glTF files.
#include <cstdint>
#include <string>
#include <vector>

namespace test_support {

inline std::string base64(const unsigned char* bytes, size_t size) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < size; i += 3) {
    const uint32_t n = (bytes[i] << 16) | ((i + 1 < size ? bytes[i + 1] : 0) << 8) | (i + 2 < size ? bytes[i + 2] : 0);
    out += t[(n >> 18) & 63];
    out += t[(n >> 12) & 63];
    out += i + 1 < size ? t[(n >> 6) & 63] : '=';
    out += i + 2 < size ? t[n & 63] : '=';
  }
  return out;
}
inline std::string base64(const std::vector<unsigned char>& b) { return base64(b.data(), b.size()); }
inline std::string base64(const std::string& b) {
  return base64(reinterpret_cast<const unsigned char*>(b.data()), b.size());
}

}  // namespace test_support
