#pragma once
// Base64 (RFC 4648, with padding), for data: URIs (the report's embedded pictures, test glTF
// files).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace io {

std::string base64(const unsigned char* bytes, size_t size);
inline std::string base64(const std::vector<unsigned char>& bytes) { return base64(bytes.data(), bytes.size()); }
inline std::string base64(std::string_view bytes) {
  return base64(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
}

}  // namespace io
