#pragma once
// Internal to texture/ (material_textures, write_gltf): the texture infos of a glTF JSON
// document's materials, and edits of them.
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "texture/io/material_textures.h"
#include "texture/io/write_gltf.h"

namespace tinygltf {
class Model;
}

namespace io::detail {

// "a/b~c" -> "a~1b~0c" (RFC 6901).
std::string escape_pointer_token(const std::string& key);

// Calls fn(slot, info) for every texture info inside `node` (an object with an integer
// "index"; "extras" skipped, arrays not entered), depth first in key order; slot is the JSON
// pointer of info relative to `node` (prefixed by `pointer`). Json: json or const json.
template <class Json, class Fn>
void for_each_texture_info(Json& node, Fn&& fn, const std::string& pointer = "") {
  if (!node.is_object()) return;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (it.key() == "extras" || !it->is_object()) continue;
    const std::string slot = pointer + "/" + escape_pointer_token(it.key());
    if (it->contains("index") && it->at("index").is_number_integer()) fn(slot, *it);
    else for_each_texture_info(*it, fn, slot);
  }
}

// Points `slot` of materials[material] at textures[texture] with texCoord 0, creating the
// texture info when absent. The texture info keeps its other fields (normalTexture.scale,
// occlusionTexture.strength, extras) but loses KHR_texture_transform (the transform is baked
// into the new image).
void set_material_texture(nlohmann::json& doc, int material, const std::string& slot, int texture);

// The texture info at `slot` of materials[material] reads TEXCOORD_n+by instead of n (its
// texCoord and KHR_texture_transform's texCoord override); nothing when there is none.
void shift_texcoord(nlohmann::json& doc, int material, const std::string& slot, int by);

// Drops textures no material references (any texture info anywhere inside materials,
// extensions included), then images and samplers no kept texture references (core "source"
// and the "source" of texture extensions such as EXT_texture_webp), renumbering what is kept;
// and removes KHR_texture_transform from extensionsUsed/extensionsRequired when no texture
// info uses it any more. Only for documents whose extensions the writer knows.
void drop_unused_textures(nlohmann::json& doc);

// Removes `name` from extensionsUsed and extensionsRequired (dropping a list left empty).
void undeclare_extension(nlohmann::json& doc, const std::string& name);

// ---- write_gltf's image and texture edits (texture/io/gltf_write_textures.cpp) ----------

// Stores bytes as a new bufferView of the document being written; returns its index.
using AddView = std::function<int(const std::vector<unsigned char>& bytes)>;

// The material "texflat_baked" that baked textures give primitives without one: plain,
// not metallic.
nlohmann::json baked_material();

// Images given by a uri (files, data: URIs) move into bufferViews (their bytes: gltf.images),
// with a mimeType (detected from the bytes, else the uri's extension, when absent) and, for
// files, the file's stem as name when they have none.
void embed_images(nlohmann::json& doc, const tinygltf::Model& gltf, const AddView& add_view);

// options.baked added as images (equal bytes and filters once) with an atlas sampler (their
// filters, CLAMP_TO_EDGE) and pointed at by their materials' slots (material -1: a new material
// "texflat_baked" for the rewritten primitives, pairs (mesh, primitive), that have none); the
// texture infos of options.old_uv_textures read TEXCOORD_n+1. Throws mesh::InvalidInput for a
// baked texture without bytes or a material that does not exist. A baked texture of page k > 0
// goes to page_materials[(material, k)], the material the primitives of that page use, and is
// dropped when there is none (no face of the material is on that page); old_uv_textures apply
// to the pages' materials too.
using PageMaterials = std::map<std::pair<int, int>, int>;
void add_baked_textures(nlohmann::json& doc, const WriteOptions& options, const std::set<std::pair<int, int>>& rewritten,
                        const PageMaterials& page_materials, const AddView& add_view);

}  // namespace io::detail
