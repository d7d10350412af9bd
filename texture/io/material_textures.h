#pragma once
// The textures a loaded glTF's materials use, as texture transfer (bake_transfer) needs them:
// every texture info of a material (core slots and extensions alike), which image, which
// TEXCOORD set, the sampler's wrap modes and filters, and KHR_texture_transform.
#include <string>
#include <vector>

#include "texture/io/image_io.h"
#include "texture/io/load_model.h"
#include "texture/io/sampler.h"

namespace io {

// A slot is where a texture info sits inside its material: a JSON pointer (RFC 6901)
// relative to the material object. The core slots:
inline const std::string kBaseColorSlot = "/pbrMetallicRoughness/baseColorTexture";
inline const std::string kMetallicRoughnessSlot = "/pbrMetallicRoughness/metallicRoughnessTexture";
inline const std::string kNormalSlot = "/normalTexture";
inline const std::string kOcclusionSlot = "/occlusionTexture";
inline const std::string kEmissiveSlot = "/emissiveTexture";
// and e.g. "/extensions/KHR_materials_sheen/sheenColorTexture" for an extension's.

// Slot order: the core slots as listed above, then the others by pointer.
bool slot_less(const std::string& a, const std::string& b);

// The property name of the slot (its last pointer token): "baseColorTexture", "sheenColorTexture".
std::string slot_name(const std::string& slot);

// What a texture's values mean, which decides how they are carried to new UVs.
enum class TextureKind {
  kColor,      // sRGB-encoded colour: baseColor, emissive, sheenColor, specularColor, and
               // KHR_materials_pbrSpecularGlossiness' diffuse and specularGlossiness
  kData,       // linear values (metallicRoughness, occlusion, clearcoat, transmission, thickness,
               // iridescence, ..., and the textures of extensions texflat does not know)
  kNormal,     // tangent-space normal map: normalTexture, clearcoatNormalTexture
  kDirection,  // KHR_materials_anisotropy: RG a tangent-space direction in [-1, 1], B strength
};
std::string to_string(TextureKind kind);
// By the slot's property name (slot_name).
TextureKind texture_kind(const std::string& slot);

// One texture info of a material: any object with an integer "index" inside the material's
// JSON (its "extras" aside), e.g. {"index": 2, "texCoord": 1}.
struct TextureReference {
  std::string slot;        // JSON pointer inside the material (see above)
  TextureKind kind = TextureKind::kData;
  int texture = -1;        // index into the glTF textures
  int image = -1;          // textures[texture].source; -1 when the texture has no core source
                           // (e.g. only EXT_texture_webp / KHR_texture_basisu)
  int texcoord = 0;        // the TEXCOORD_n set it reads (KHR_texture_transform's texCoord
                           // override applied)
  WrapMode wrap_u = WrapMode::kRepeat;  // sampler wrapS (repeat without a sampler)
  WrapMode wrap_v = WrapMode::kRepeat;  // sampler wrapT
  int mag_filter = -1;                  // sampler magFilter / minFilter (glTF enums such as
  int min_filter = -1;                  // 9729 LINEAR, 9987 LINEAR_MIPMAP_LINEAR); -1: unset
  TextureTransform transform;           // KHR_texture_transform (identity when absent)
  bool has_transform = false;           // the texture info has KHR_texture_transform
};

struct MaterialTextures {
  // Every texture info of the material: the core slots in the order above, then the others
  // by slot (pointer order). Infos whose index is not a texture of the file are left out.
  std::vector<TextureReference> slots;
};

// Per material of the model (Model::materials order). OBJ/PLY/OFF models give empty entries
// (their materials carry no textures here).
std::vector<MaterialTextures> material_textures(const Model& model);

// The decoded pixels of glTF images[image] (PNG or JPEG; embedded as a data URI or bufferView,
// or an external file, which load_model has already read relative to the input file).
// Values as stored (texture/io/image_io.h: no colour conversion).
// Throws mesh::InvalidInput when image is out of range or the model is not glTF, and
// mesh::IoError when the bytes cannot be decoded (e.g. WebP, KTX2), naming the image.
// options.keep_texels: decoded at the size the caller can use (image_io.h).
Image material_image(const Model& model, int image, const DecodeOptions& options = {});

// True when glTF images[image] holds JPEG bytes (by their signature); false for other or
// missing data. Throws mesh::InvalidInput as material_image does.
bool is_jpeg_image(const Model& model, int image);

// The colour table of model.images[image] when it is a palette PNG (png_palette), else empty.
std::vector<Rgba8> image_palette(const Model& model, int image);

}  // namespace texture
