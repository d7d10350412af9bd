#pragma once
// The triangle primitives of a glTF document tinygltf has loaded: accessors decoded by our own
// reader (strides, normalization, sparse, a memory budget from the file's size), Draco
// decoding, morph targets, every index checked.
#include <tiny_gltf.h>

#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "texture/io/readers.h"

namespace io::detail {

// What reading the primitives needs of the whole document.
struct GltfDocument {
  const std::filesystem::path& file;
  const LoadOptions& options;
  const tinygltf::Model& gltf;
  const nlohmann::json& j;                // the (repaired) JSON tinygltf read
  const std::set<std::string>& required;  // extensionsRequired
  bool quantization;                      // KHR_mesh_quantization declared
  size_t file_bytes;                      // the input's size (the decoding budget)
};

// Appends to read the triangle primitives of meshes ((mesh, first node), in order); other
// modes and primitives without POSITION are skipped with a warning.
void read_primitives(const GltfDocument& doc, const std::vector<std::pair<int, int>>& meshes, ReadResult& read);

}  // namespace io::detail
