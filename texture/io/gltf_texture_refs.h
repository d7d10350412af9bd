#pragma once
// Internal to texture/ (write_gltf): edits of the texture references of a glTF JSON document.
#include <nlohmann/json.hpp>
#include <string>

#include "texture/io/material_textures.h"

namespace io::detail {

// Points slot `slot` of materials[material] at textures[texture] with texCoord 0. The texture
// info keeps its other fields (normalTexture.scale, occlusionTexture.strength, extras) but
// loses KHR_texture_transform (the transform is baked into the new image).
void set_material_texture(nlohmann::json& doc, int material, TextureSlot slot, int texture);

// Drops textures no material references (any "...Texture" object with an "index" anywhere
// inside materials, extensions included), then images and samplers no kept texture references
// (core "source" and the "source" of texture extensions such as EXT_texture_webp), renumbering
// what is kept; and removes KHR_texture_transform from extensionsUsed/extensionsRequired when
// no texture info uses it any more. Only for documents whose extensions the writer knows.
void drop_unused_textures(nlohmann::json& doc);

// Removes `name` from extensionsUsed and extensionsRequired (dropping a list left empty).
void undeclare_extension(nlohmann::json& doc, const std::string& name);

}  // namespace io::detail
