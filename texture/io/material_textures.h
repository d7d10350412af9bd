#pragma once
// The textures a loaded glTF's materials use, as texture transfer (bake_transfer) needs them:
// which image, which TEXCOORD set, the sampler's wrap modes and KHR_texture_transform.
#include <string>
#include <vector>

#include "texture/io/image_io.h"
#include "texture/io/load_model.h"
#include "texture/io/sampler.h"

namespace io {

// The core glTF 2.0 material texture slots.
enum class TextureSlot { kBaseColor, kMetallicRoughness, kNormal, kOcclusion, kEmissive };
constexpr int kTextureSlotCount = 5;
constexpr TextureSlot kTextureSlots[kTextureSlotCount] = {TextureSlot::kBaseColor, TextureSlot::kMetallicRoughness,
                                                          TextureSlot::kNormal, TextureSlot::kOcclusion,
                                                          TextureSlot::kEmissive};

// The glTF property name: "baseColorTexture", "metallicRoughnessTexture", "normalTexture",
// "occlusionTexture", "emissiveTexture".
std::string to_string(TextureSlot slot);
// baseColor and emissive hold sRGB-encoded colour; the others linear data.
bool is_color_slot(TextureSlot slot);

// One texture info of a material (glTF textureInfo / normalTextureInfo / occlusionTextureInfo).
struct TextureReference {
  TextureSlot slot = TextureSlot::kBaseColor;
  int texture = -1;        // index into the glTF textures
  int image = -1;          // textures[texture].source; -1 when the texture has no core source
                           // (e.g. only EXT_texture_webp / KHR_texture_basisu)
  int texcoord = 0;        // the TEXCOORD_n set it reads (KHR_texture_transform's texCoord
                           // override applied)
  WrapMode wrap_u = WrapMode::kRepeat;  // sampler wrapS (repeat without a sampler)
  WrapMode wrap_v = WrapMode::kRepeat;  // sampler wrapT
  TextureTransform transform;           // KHR_texture_transform (identity when absent)
  bool has_transform = false;           // the texture info has KHR_texture_transform
};

struct MaterialTextures {
  std::vector<TextureReference> slots;  // the core slots that are set, in TextureSlot order
  std::vector<std::string> others;      // JSON paths of the texture infos in material extensions
                                        // (e.g. "extensions.KHR_materials_clearcoat.clearcoatTexture")
};

// Per material of the model (Model::materials order). OBJ/PLY/OFF models give empty entries
// (their materials carry no textures here).
std::vector<MaterialTextures> material_textures(const Model& model);

// The decoded pixels of glTF images[image] (PNG or JPEG; embedded as a data URI or bufferView,
// or an external file, which load_model has already read relative to the input file).
// Values as stored (texture/io/image_io.h: no colour conversion).
// Throws mesh::InvalidInput when image is out of range or the model is not glTF, and
// mesh::IoError when the bytes cannot be decoded (e.g. WebP, KTX2), naming the image.
Image material_image(const Model& model, int image);

}  // namespace io
